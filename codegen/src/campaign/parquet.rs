//! `runs.parquet` (feature `parquet`): the columns of `runs.csv` in one row
//! group, `run` and `seed` as unsigned 64-bit integers, every other column an
//! optional double (null where a run failed). Written with the `parquet`
//! crate's column writers (no arrow arrays); pandas and polars read it.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::{ConvertedType, Repetition, Type as PhysicalType};
use parquet::data_type::{DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use super::CampaignError;
use super::table::Table;

fn schema(table: &Table) -> Result<Type, parquet::errors::ParquetError> {
    let unsigned = |name: &str| {
        Type::primitive_type_builder(name, PhysicalType::INT64)
            .with_repetition(Repetition::REQUIRED)
            .with_converted_type(ConvertedType::UINT_64)
            .build()
            .map(Arc::new)
    };
    let mut fields = vec![unsigned("run")?, unsigned("seed")?];
    for name in table.dispersions.iter().chain(&table.finals) {
        let t =
            Type::primitive_type_builder(name, PhysicalType::DOUBLE).with_repetition(Repetition::OPTIONAL).build()?;
        fields.push(Arc::new(t));
    }
    Type::group_type_builder("runs").with_fields(fields).build()
}

/// Writes `table` to `path`; returns `path`.
pub fn write_parquet(path: &Path, table: &Table) -> Result<PathBuf, CampaignError> {
    write(path, table).map_err(|e| CampaignError::Output(format!("{}: {e}", path.display())))?;
    Ok(path.to_owned())
}

fn write(path: &Path, table: &Table) -> Result<(), Box<dyn std::error::Error>> {
    let file = File::create(path)?;
    let props = Arc::new(WriterProperties::builder().set_created_by("eomgen campaign".into()).build());
    let mut writer = SerializedFileWriter::new(file, Arc::new(schema(table)?), props)?;
    let mut group = writer.next_row_group()?;
    let integers: [Vec<i64>; 2] = [
        table.rows.iter().map(|r| r.run as i64).collect(),
        // The u64 bit pattern; the logical type marks it unsigned.
        table.rows.iter().map(|r| r.seed as i64).collect(),
    ];
    let names: Vec<&String> = table.dispersions.iter().chain(&table.finals).collect();
    let mut column = 0;
    while let Some(mut col) = group.next_column()? {
        if column < 2 {
            col.typed::<Int64Type>().write_batch(&integers[column], None, None)?;
        } else {
            let values = table.column(names[column - 2]).unwrap_or_default();
            let present: Vec<f64> = values.iter().flatten().copied().collect();
            let levels: Vec<i16> = values.iter().map(|v| i16::from(v.is_some())).collect();
            col.typed::<DoubleType>().write_batch(&present, Some(&levels), None)?;
        }
        col.close()?;
        column += 1;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}
