//! Running a campaign's runs on all cores (rayon): any [`System`] per run,
//! the interpreter's or compiled code's (`DynamicsSystem` of a generated model),
//! with a controller per run (the control-law hook).

use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

use eomgen_runtime::System;
use eomgen_runtime::simulate::{ColumnNames, Trajectory, simulate};
use rayon::prelude::*;

use super::CampaignError;
use super::disperse::{RunInput, prepare};
use super::file::Campaign;
use crate::interp::Interpreted;
use crate::model::Model;

/// What one run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The run index.
    pub run: u64,
    /// Its seed.
    pub seed: u64,
    /// Dispersion values, in file order (`runs.csv`).
    pub values: Vec<f64>,
    /// The last trajectory row (the `final.<column>` values), or why the run failed.
    pub outcome: Result<Vec<f64>, String>,
    /// The whole trajectory, for the runs asked to keep it.
    pub trajectory: Option<Trajectory>,
}

/// How to run.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Worker threads (`None`: all cores, or `RAYON_NUM_THREADS`).
    pub jobs: Option<usize>,
    /// Keep the trajectories of runs `0 .. keep_trajectories`.
    pub keep_trajectories: u64,
}

/// A system and a controller `u = f(t, x)` for one dispersed run.
pub type RunSetup<S, C> = Result<(S, C), String>;

/// The `final.<column>` names: the trajectory CSV header of the model, prefixed.
pub fn final_columns(model: &Model) -> Vec<String> {
    let names = ColumnNames { q: model.q_names(), v: model.v_names(), u: model.u_names() };
    Trajectory::csv_header(&names).into_iter().map(|c| format!("final.{c}")).collect()
}

/// The last row of a trajectory in `Trajectory::csv_header` order.
pub fn final_row(t: &Trajectory) -> Option<Vec<f64>> {
    let i = t.len().checked_sub(1)?;
    let mut row = vec![t.times[i]];
    row.extend_from_slice(t.state(i));
    row.extend_from_slice(t.input(i));
    row.extend([t.kinetic_energy[i], t.potential_energy[i], t.energy[i]]);
    row.extend(t.linear_momentum[i]);
    row.extend(t.angular_momentum[i]);
    Some(row)
}

/// Runs `runs` of `campaign` in parallel. `setup` makes the system and the
/// controller of a run from its dispersed, validated model; `progress` is
/// called with the number of runs done after each run. Results come in run
/// order; a failed run (invalid dispersed model, refused setup, integration
/// error) is a result with its reason, not an error of the campaign.
pub fn run_with<S, C, F>(
    campaign: &Campaign,
    runs: Range<u64>,
    options: &RunOptions,
    progress: &(dyn Fn(u64) + Sync),
    setup: F,
) -> Result<Vec<RunResult>, CampaignError>
where
    S: System,
    C: FnMut(f64, &[f64], &mut [f64]),
    F: Fn(&RunInput, &Model) -> RunSetup<S, C> + Sync,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.unwrap_or(0))
        .build()
        .map_err(|e| CampaignError::Usage(format!("cannot start the worker threads: {e}")))?;
    let done = AtomicU64::new(0);
    let results = pool.install(|| {
        runs.into_par_iter()
            .map(|k| {
                let result = one_run(campaign, k, options, &setup);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                result
            })
            .collect()
    });
    Ok(results)
}

fn one_run<S, C, F>(campaign: &Campaign, k: u64, options: &RunOptions, setup: &F) -> RunResult
where
    S: System,
    C: FnMut(f64, &[f64], &mut [f64]),
    F: Fn(&RunInput, &Model) -> RunSetup<S, C>,
{
    let input = prepare(campaign, k);
    let outcome = input.model.as_ref().map_err(Clone::clone).and_then(|model| {
        let (mut system, controller) = setup(&input, model)?;
        let (q0, v0) = model.initial_state();
        let x0: Vec<f64> = q0.into_iter().chain(v0).collect();
        simulate(&mut system, &x0, controller, &campaign.options).map_err(|e| format!("simulation stopped: {e}"))
    });
    let (outcome, trajectory) = match outcome {
        Ok(t) => match final_row(&t) {
            Some(row) if row.len() == final_columns(&campaign.model).len() => {
                (Ok(row), (k < options.keep_trajectories).then_some(t))
            }
            _ => (Err("the system's trajectory does not have the model's columns".to_string()), None),
        },
        Err(e) => (Err(e), None),
    };
    RunResult { run: k, seed: input.seed, values: input.values, outcome, trajectory }
}

/// The interpreter set up for a campaign: derived once with every dispersed
/// parameter symbolic, then per run a copy with the run's values.
#[derive(Debug, Clone)]
pub struct InterpretedCampaign {
    template: Interpreted,
    /// Canonical paths of the dispersed parameters.
    params: Vec<(String, crate::model::ParamRef)>,
}

impl InterpretedCampaign {
    /// Derive `campaign`'s model once, with every dispersed parameter symbolic.
    pub fn new(campaign: &Campaign) -> Self {
        let mut model = campaign.model.clone();
        let mut params = Vec::new();
        for d in &campaign.dispersions {
            if let super::file::Target::Param(p) = d.target {
                let path = model.param_path(p);
                if !model.parameters().iter().any(|q| q.path == path) {
                    model.symbolic.push(path.clone());
                }
                params.push((path, p));
            }
        }
        InterpretedCampaign { template: Interpreted::from_derived(&crate::derive::derive(&model)), params }
    }

    /// The system of one run: the template with the dispersed model's parameter values.
    pub fn system(&self, model: &Model) -> Result<Interpreted, String> {
        let mut system = self.template.clone();
        for (path, p) in &self.params {
            system.set_param(path, model.param_value(*p)).map_err(|e| e.to_string())?;
        }
        Ok(system)
    }

    /// Runs the campaign torque-free (all inputs zero) on the interpreter.
    pub fn run(
        &self,
        campaign: &Campaign,
        runs: Range<u64>,
        options: &RunOptions,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<RunResult>, CampaignError> {
        run_with(campaign, runs, options, progress, |_, model| {
            Ok((self.system(model)?, |_t: f64, _x: &[f64], u: &mut [f64]| u.fill(0.0)))
        })
    }
}
