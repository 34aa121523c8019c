//! Sample times of a simulation.

use crate::SimError;

/// Most samples a grid may hold.
const MAX_SAMPLES: f64 = 1e8;

/// Strictly increasing sample times `t_0 < t_1 < ... < t_K`; the simulation starts at `t_0`.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeGrid {
    times: Vec<f64>,
    /// The nominal step of a uniform grid (`t_k = t_0 + k dt` except possibly the last sample).
    step: Option<f64>,
}

impl TimeGrid {
    /// `t_0 = start`, `t_k = start + k dt`, up to and including `end` (the last step is shorter
    /// when `end - start` is not a multiple of `dt`).
    ///
    /// ```
    /// let g = obsblock_sim::TimeGrid::uniform(0.0, 1.0, 0.25).unwrap();
    /// assert_eq!(g.times(), &[0.0, 0.25, 0.5, 0.75, 1.0]);
    /// ```
    pub fn uniform(start: f64, end: f64, dt: f64) -> Result<Self, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidStep { dt });
        }
        if !(start.is_finite() && end.is_finite() && end > start) {
            return Err(SimError::InvalidTimeSpan { start, end });
        }
        let span = end - start;
        let ratio = span / dt;
        if ratio.is_nan() || ratio >= MAX_SAMPLES {
            return Err(SimError::GridSize {
                samples: ratio + 1.0,
            });
        }
        // A span within rounding of a whole number of steps ends on a full step.
        let whole = ratio.round();
        let steps = if (ratio - whole).abs() <= 1e-9 * ratio.max(1.0) {
            whole as usize
        } else {
            ratio.floor() as usize
        };
        let mut times: Vec<f64> = (0..=steps).map(|k| start + k as f64 * dt).collect();
        if let Some(last) = times.last_mut() {
            if (end - *last).abs() <= 1e-9 * dt {
                *last = end;
            } else {
                times.push(end);
            }
        }
        Ok(Self {
            times,
            step: Some(dt),
        })
    }

    /// Arbitrary sample times (finite, strictly increasing, at least one).
    pub fn from_times(times: Vec<f64>) -> Result<Self, SimError> {
        if times.is_empty() || times.len() as f64 > MAX_SAMPLES {
            return Err(SimError::GridSize {
                samples: times.len() as f64,
            });
        }
        for (k, t) in times.iter().enumerate() {
            if !t.is_finite() || (k > 0 && *t <= times[k - 1]) {
                return Err(SimError::NonIncreasingTimes { sample: k + 1 });
            }
        }
        Ok(Self { times, step: None })
    }

    /// The sample times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Start time `t_0`.
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// End time `t_K`.
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether the grid has only its start time (grids are never empty).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The step `t_{k+1} - t_k`, with the nominal `dt` on a uniform grid (so every full step is
    /// bitwise the same and one matrix exponential serves them all).
    pub(crate) fn step(&self, k: usize) -> f64 {
        let h = self.times[k + 1] - self.times[k];
        match self.step {
            Some(dt) if (h - dt).abs() <= 1e-9 * dt => dt,
            _ => h,
        }
    }
}
