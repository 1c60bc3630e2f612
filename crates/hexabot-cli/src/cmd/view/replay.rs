//! The leg's replay as the page receives it: `DIR/samples.csv` read by
//! `formats/leg_samples.rs` (the one reader of that file), thinned to at most
//! [`MAX_VIEW_SAMPLES`].

pub use crate::formats::leg_samples::{load_replay as load, Dynamics, Replay, Series};

/// Most samples the page receives: a longer run is thinned to every k-th sample (and the
/// last), keeping the JSON near 15 MB and playback smooth; 20 000 is 20 s at 1 kHz.
pub const MAX_VIEW_SAMPLES: usize = 20_000;

impl Replay {
    /// At most `max` samples: every k-th (k = ⌈n / max⌉) and always the last.
    pub fn thinned(&self, max: usize) -> Replay {
        let (n, max) = (self.t.len(), max.max(2));
        if n <= max {
            return self.clone();
        }
        let k = n.div_ceil(max - 1);
        let mut idx: Vec<usize> = (0..n).step_by(k).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        Replay {
            source: self.source.clone(),
            t: idx.iter().map(|&i| self.t[i]).collect(),
            q: idx.iter().map(|&i| self.q[i].clone()).collect(),
            series: self.series.as_ref().map(|s| Series {
                name: s.name.clone(),
                unit: s.unit.clone(),
                values: idx.iter().map(|&i| s.values[i]).collect(),
            }),
            summary: self.summary.clone(),
            samples_in_file: self.samples_in_file,
            dynamics: self.dynamics.as_ref().map(|d| pick(d, &idx)),
        }
    }
}

/// The multibody samples at `idx`, in that order.
fn pick(d: &Dynamics, idx: &[usize]) -> Dynamics {
    Dynamics {
        q: idx.iter().map(|&i| d.q[i].clone()).collect(),
        tau: d.tau.as_ref().map(|v| idx.iter().map(|&i| v[i].clone()).collect()),
        foot_error: d.foot_error.as_ref().map(|v| idx.iter().map(|&i| v[i]).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::{Dynamics, Replay};

    #[test]
    fn thinning_keeps_the_first_and_last_samples_and_at_most_max() {
        let n = 10_001;
        let r = Replay {
            source: String::new(),
            t: (0..n).map(|i| i as f64).collect(),
            q: (0..n).map(|i| vec![i as f64]).collect(),
            series: None,
            summary: None,
            samples_in_file: n,
            dynamics: None,
        };
        for max in [2, 3, 100, 999, 10_000] {
            let th = r.thinned(max);
            assert!(th.t.len() <= max, "{max}: {}", th.t.len());
            assert_eq!(th.t[0], 0.0);
            assert_eq!(*th.t.last().unwrap(), (n - 1) as f64);
            assert!(th.t.windows(2).all(|w| w[0] < w[1]));
        }
        assert_eq!(r.thinned(n).t.len(), n);
    }

    #[test]
    fn thinning_keeps_a_multibody_runs_columns_on_the_same_samples() {
        let n = 1_001;
        let sample = |i: usize| i as f64;
        let r = Replay {
            source: String::new(),
            t: (0..n).map(sample).collect(),
            q: (0..n).map(|i| vec![sample(i)]).collect(),
            series: None,
            summary: None,
            samples_in_file: n,
            dynamics: Some(Dynamics {
                q: (0..n).map(|i| vec![-sample(i)]).collect(),
                tau: Some((0..n).map(|i| vec![2.0 * sample(i)]).collect()),
                foot_error: Some((0..n).map(|i| 3.0 * sample(i)).collect()),
            }),
        };
        let th = r.thinned(100);
        let d = th.dynamics.unwrap();
        for (k, &t) in th.t.iter().enumerate() {
            assert_eq!(d.q[k], vec![-t]);
            assert_eq!(d.tau.as_ref().unwrap()[k], vec![2.0 * t]);
            assert_eq!(d.foot_error.as_ref().unwrap()[k], 3.0 * t);
        }
    }
}
