//! A recorded trajectory as the plots and animations need it: times, `q`, `v`
//! and the conserved quantities, matched to a [`Model`] by column name.
//!
//! Sources: the CSV that `eomgen-runtime` writes (`t`, the `q` names, the `v`
//! names, the inputs, `kinetic_energy, potential_energy, energy,
//! linear_momentum.x|y|z, angular_momentum.x|y|z`), read by header name so
//! that extra, missing or reordered columns are handled; or an in-memory
//! [`eomgen_runtime::simulate::Trajectory`].

use std::collections::HashMap;
use std::path::Path;

use eomgen_runtime::simulate::Trajectory;

use super::VizError;
use crate::model::Model;

/// Samples of one trajectory of one model. `q[i]` has `model.nq()` entries,
/// `v[i]` (when present) `model.nv()`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    /// Non-decreasing, finite (s).
    pub times: Vec<f64>,
    /// Position coordinates per sample.
    pub q: Vec<Vec<f64>>,
    /// `None` when the source had no velocity columns.
    pub v: Option<Vec<Vec<f64>>>,
    /// Total energy (J), when recorded.
    pub energy: Option<Vec<f64>>,
    /// Linear momentum in the inertial frame (N s), when recorded.
    pub linear_momentum: Option<Vec<[f64; 3]>>,
    /// Angular momentum about the inertial origin, inertial axes (N m s), when recorded.
    pub angular_momentum: Option<Vec<[f64; 3]>>,
}

impl Samples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Reads a trajectory CSV file (see the module note).
    pub fn from_csv_file(model: &Model, path: impl AsRef<Path>) -> Result<Self, VizError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| VizError::io(path, source))?;
        Self::from_csv_str(model, &text).map_err(|e| e.in_file(path))
    }

    /// Parses trajectory CSV text: a header row naming the columns, then one
    /// row of numbers per sample. Columns are found by name; `t` and every
    /// `q` column of the model are required, the `v` columns all-or-none, the
    /// energy and momentum columns optional; other columns are ignored.
    pub fn from_csv_str(model: &Model, text: &str) -> Result<Self, VizError> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header_line)) = lines.next() else {
            return Err(VizError::csv(1, "the file is empty (expected a header row)"));
        };
        let header = split_csv_row(header_line);
        let cols = CsvColumns::find(model, &header)?;
        let mut s = Samples {
            v: cols.v.as_ref().map(|_| Vec::new()),
            energy: cols.energy.map(|_| Vec::new()),
            linear_momentum: cols.p.map(|_| Vec::new()),
            angular_momentum: cols.h.map(|_| Vec::new()),
            ..Samples::default()
        };
        for (line_index, line) in lines {
            cols.push_row(&mut s, &split_csv_row(line), &header, line_index + 1)?;
        }
        if s.is_empty() {
            return Err(VizError::csv(1, "the file has a header but no samples"));
        }
        Ok(s)
    }

    /// Takes the samples of a simulation run of `model`. The state layout must
    /// match (`nq`, `nv`); names, when the trajectory has them, must too.
    pub fn from_trajectory(model: &Model, trajectory: &Trajectory) -> Result<Self, VizError> {
        if trajectory.nq != model.nq() || trajectory.nv != model.nv() {
            return Err(VizError::Mismatch(format!(
                "the trajectory has nq = {}, nv = {}; the model `{}` has nq = {}, nv = {}",
                trajectory.nq,
                trajectory.nv,
                model.name,
                model.nq(),
                model.nv()
            )));
        }
        let names = &trajectory.names;
        if !names.q.is_empty() && names.q != model.q_names() {
            return Err(VizError::Mismatch(format!(
                "the trajectory's coordinates {:?} are not the model's {:?}",
                names.q,
                model.q_names()
            )));
        }
        if trajectory.is_empty() {
            return Err(VizError::Mismatch("the trajectory has no samples".into()));
        }
        let n = trajectory.len();
        let complete = |len: usize| len == n;
        Ok(Samples {
            times: trajectory.times.clone(),
            q: (0..n).map(|i| trajectory.q(i).to_vec()).collect(),
            v: Some((0..n).map(|i| trajectory.v(i).to_vec()).collect()),
            energy: complete(trajectory.energy.len()).then(|| trajectory.energy.clone()),
            linear_momentum: complete(trajectory.linear_momentum.len()).then(|| trajectory.linear_momentum.clone()),
            angular_momentum: complete(trajectory.angular_momentum.len()).then(|| trajectory.angular_momentum.clone()),
        })
    }
}

/// Where the trajectory's columns are in a CSV header.
struct CsvColumns {
    t: usize,
    q: Vec<usize>,
    v: Option<Vec<usize>>,
    energy: Option<usize>,
    p: Option<[usize; 3]>,
    h: Option<[usize; 3]>,
}

impl CsvColumns {
    /// The columns of `model` in `header`; `t` and every `q` are required.
    fn find(model: &Model, header: &[String]) -> Result<Self, VizError> {
        let index: HashMap<&str, usize> = header.iter().enumerate().map(|(i, h)| (h.as_str(), i)).collect();

        let column = |name: &str| index.get(name).copied();
        let required: Vec<String> = std::iter::once("t".to_owned()).chain(model.q_names()).collect();
        let missing: Vec<String> = required.iter().filter(|n| column(n).is_none()).cloned().collect();
        if !missing.is_empty() {
            return Err(VizError::MissingColumns { file: None, missing, found: header.to_vec() });
        }
        let t_col = column("t").unwrap_or(0);
        let q_cols: Vec<usize> = model.q_names().iter().filter_map(|n| column(n)).collect();
        let v_cols: Option<Vec<usize>> = model.v_names().iter().map(|n| column(n)).collect();
        let energy_col = column("energy");
        let triple = |prefix: &str| -> Option<[usize; 3]> {
            Some([column(&format!("{prefix}.x"))?, column(&format!("{prefix}.y"))?, column(&format!("{prefix}.z"))?])
        };
        let (p_cols, h_cols) = (triple("linear_momentum"), triple("angular_momentum"));
        Ok(CsvColumns { t: t_col, q: q_cols, v: v_cols, energy: energy_col, p: p_cols, h: h_cols })
    }

    /// Appends the sample of one CSV row (`line_no` from 1) to `s`.
    fn push_row(&self, s: &mut Samples, fields: &[String], header: &[String], line_no: usize) -> Result<(), VizError> {
        if fields.len() != header.len() {
            return Err(VizError::csv(
                line_no,
                format!("{} fields, the header has {}", fields.len(), header.len()),
            ));
        }
        let number = |col: usize| -> Result<f64, VizError> {
            let field = fields[col].trim();
            field.parse::<f64>().map_err(|_| {
                VizError::csv(line_no, format!("column `{}`: `{field}` is not a number", header[col]))
            })
        };
        let t = number(self.t)?;
        if !t.is_finite() {
            return Err(VizError::csv(line_no, format!("time `{t}` is not finite")));
        }
        if let Some(&prev) = s.times.last()
            && t < prev
        {
            return Err(VizError::csv(line_no, format!("time {t} is earlier than the previous sample's {prev}")));
        }
        s.times.push(t);
        s.q.push(self.q.iter().map(|&c| number(c)).collect::<Result<_, _>>()?);
        if let (Some(cols), Some(v)) = (&self.v, &mut s.v) {
            v.push(cols.iter().map(|&c| number(c)).collect::<Result<_, _>>()?);
        }
        if let (Some(c), Some(e)) = (self.energy, &mut s.energy) {
            e.push(number(c)?);
        }
        if let (Some(cols), Some(p)) = (self.p, &mut s.linear_momentum) {
            p.push([number(cols[0])?, number(cols[1])?, number(cols[2])?]);
        }
        if let (Some(cols), Some(h)) = (self.h, &mut s.angular_momentum) {
            h.push([number(cols[0])?, number(cols[1])?, number(cols[2])?]);
        }
        Ok(())
    }
}

/// Splits one CSV row (RFC 4180 quoting: `"a,b"`, `""` for a quote inside).
fn split_csv_row(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.trim_end_matches('\r').chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', true) => quoted = false,
            ('"', false) if field.trim().is_empty() => {
                field.clear();
                quoted = true;
            }
            (',', false) => fields.push(std::mem::take(&mut field).trim().to_owned()),
            _ => field.push(c),
        }
    }
    fields.push(field.trim().to_owned());
    fields
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rows_split_with_quotes() {
        assert_eq!(split_csv_row("t, a ,\"b,c\",\"d\"\"e\"\r"), ["t", "a", "b,c", "d\"e"]);
        assert_eq!(split_csv_row(""), [""]);
    }
}
