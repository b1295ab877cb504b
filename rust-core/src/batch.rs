//! N vehicles stepped in one call, in parallel with rayon.
//!
//! Each vehicle's step reads and writes only its own state, so the result is bit for bit that of
//! N independent single-vehicle runs whatever the thread count or scheduling. Nothing is
//! allocated per step: outputs go into a caller-owned `N x N_OUTPUTS` buffer.

use rayon::prelude::*;

use crate::error::ParamError;
use crate::outputs::N_OUTPUTS;
use crate::vehicle::{Input, Status, Vehicle};

/// Vehicles per rayon task: enough work per task to amortise scheduling.
const CHUNK: usize = 32;

/// The private pool for a `threads` setting (0 = rayon's global pool, 1 = serial: no pool).
pub(crate) fn thread_pool(threads: usize) -> Result<Option<rayon::ThreadPool>, ParamError> {
    if threads < 2 {
        return Ok(None);
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(Some)
        .map_err(|e| ParamError::Invalid { what: format!("cannot start {threads} threads: {e}") })
}

pub struct Batch {
    vehicles: Vec<Vehicle>,
    /// Private pool for `threads >= 2`; `None` with `serial` false means rayon's global pool.
    pool: Option<rayon::ThreadPool>,
    serial: bool,
}

impl Batch {
    /// A batch of `vehicles`, stepped with `threads` threads: 0 = rayon's global pool,
    /// 1 = serially on the calling thread, n >= 2 = a private pool of n threads.
    pub fn new(vehicles: Vec<Vehicle>, threads: usize) -> Result<Self, ParamError> {
        if vehicles.is_empty() {
            return Err(ParamError::Invalid { what: "a batch needs at least one vehicle".into() });
        }
        Ok(Batch { vehicles, pool: thread_pool(threads)?, serial: threads == 1 })
    }

    pub fn len(&self) -> usize {
        self.vehicles.len()
    }
    pub fn is_empty(&self) -> bool {
        self.vehicles.is_empty()
    }
    pub fn vehicles(&self) -> &[Vehicle] {
        &self.vehicles
    }
    pub fn vehicles_mut(&mut self) -> &mut [Vehicle] {
        &mut self.vehicles
    }

    /// Step every vehicle with its input and write its outputs row into `out`.
    /// All inputs are validated first: on error nothing has moved.
    pub fn step(&mut self, inputs: &[Input], out: &mut [f64], status: &mut [Status]) -> Result<(), ParamError> {
        let n = self.vehicles.len();
        if inputs.len() != n || out.len() != n * N_OUTPUTS || status.len() != n {
            return Err(ParamError::Invalid {
                what: format!(
                    "batch of {n} needs {n} inputs, {} output values and {n} statuses (got {}, {}, {})",
                    n * N_OUTPUTS,
                    inputs.len(),
                    out.len(),
                    status.len()
                ),
            });
        }
        for (i, input) in inputs.iter().enumerate() {
            input.validate().map_err(|e| ParamError::Invalid { what: format!("env {i}: {e}") })?;
        }
        let work = |(((v, input), row), st): (((&mut Vehicle, &Input), &mut [f64]), &mut Status)| {
            *st = v.step_unchecked(input, None);
            v.outputs().write_row(row);
        };
        let vehicles = &mut self.vehicles;
        if self.serial {
            vehicles.iter_mut().zip(inputs).zip(out.chunks_exact_mut(N_OUTPUTS)).zip(status.iter_mut()).for_each(work);
        } else {
            let mut run = move || {
                vehicles
                    .par_iter_mut()
                    .zip(inputs.par_iter())
                    .zip(out.par_chunks_exact_mut(N_OUTPUTS))
                    .zip(status.par_iter_mut())
                    .with_min_len(CHUNK)
                    .for_each(work)
            };
            match &self.pool {
                Some(pool) => pool.install(run),
                None => run(),
            }
        }
        Ok(())
    }
}
