//! What the sensors report: the true poses with optional noise, readings
//! that drop out, and faults injected for tests. All randomness comes from
//! one `ChaCha8Rng` drawn in a fixed order once per step, so a seed gives
//! the same readings however often they are asked for.

use mend_world::{Poses, Scenario};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::error::SimError;
use crate::planner::PrmConfig;

/// Noise added to every coordinate of every object's pose (not to the end
/// effector's, which comes from the robot's own joint readings).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub enum Noise {
    /// Exact readings.
    #[default]
    None,
    /// Zero-mean gaussian noise.
    Gaussian {
        /// The standard deviation, metres.
        sigma: f64,
    },
    /// Uniform noise in `[-half_width, half_width]`.
    Uniform {
        /// Half the width of the interval, metres.
        half_width: f64,
    },
}

/// A fault injected on purpose, to test how the runtime copes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Fault {
    /// The `occurrence`-th execution (counting from 1) of the skill named
    /// `skill` fails once `fraction` of it is done: the base stops where it
    /// is, an arm motion leaves the object where it was.
    FailSkill {
        /// The skill's name.
        skill: String,
        /// Which of its executions fails, from 1.
        occurrence: u32,
        /// How much of it is done when it fails, in `[0, 1]`.
        fraction: f64,
    },
    /// The reading of user input `input` shows the opposite of its value
    /// for one step: the first reading taken at or after `at` seconds.
    FlickerInput {
        /// The user input's name.
        input: String,
        /// Simulated time, seconds.
        at: f64,
    },
    /// The reading named `reading` (an object or a user input) is missing
    /// for one step: the first reading taken at or after `at` seconds.
    DropReading {
        /// The object's or user input's name.
        reading: String,
        /// Simulated time, seconds.
        at: f64,
    },
    /// The `occurrence`-th execution (counting from 1) of the skill named
    /// `skill` hangs: it is reported running and never moves (a base whose
    /// drivers stopped answering).
    HangSkill {
        /// The skill's name.
        skill: String,
        /// Which of its executions hangs, from 1.
        occurrence: u32,
    },
}

/// How the simulator senses and fails, beyond the scenario's settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimOptions {
    /// Seed of the sensor randomness; `None`: the scenario's
    /// `simulator.seed`.
    pub seed: Option<u64>,
    /// Noise on the objects' poses.
    pub noise: Noise,
    /// Probability that an object's reading is missing in a step.
    pub dropout: f64,
    /// Faults injected during the run.
    pub faults: Vec<Fault>,
    /// Planner settings; `None`: the defaults, seeded with the scenario's
    /// `simulator.seed`.
    pub planner: Option<PrmConfig>,
    /// Pick and place only from a floor region the table lists in `reach`.
    pub check_reach: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            seed: None,
            noise: Noise::None,
            dropout: 0.0,
            faults: Vec::new(),
            planner: None,
            check_reach: true,
        }
    }
}

impl SimOptions {
    pub(crate) fn validate(&self, scen: &Scenario) -> Result<(), SimError> {
        let bad = |name: &str, message: &str| Err(SimError::Setting { name: name.into(), message: message.into() });
        match self.noise {
            Noise::Gaussian { sigma: x } | Noise::Uniform { half_width: x } if !(x.is_finite() && x >= 0.0) => {
                return bad("noise", "the spread must be a finite number >= 0");
            }
            _ => {}
        }
        if !(0.0..=1.0).contains(&self.dropout) {
            return bad("dropout", "a probability, between 0 and 1");
        }
        for f in &self.faults {
            match f {
                Fault::FailSkill { occurrence, fraction, .. } => {
                    if *occurrence == 0 {
                        return bad("faults", "FailSkill.occurrence counts from 1");
                    }
                    if !(0.0..=1.0).contains(fraction) {
                        return bad("faults", "FailSkill.fraction must be between 0 and 1");
                    }
                }
                Fault::HangSkill { occurrence, .. } => {
                    if *occurrence == 0 {
                        return bad("faults", "HangSkill.occurrence counts from 1");
                    }
                }
                Fault::FlickerInput { input, at } => {
                    if scen.user_input(input).is_none() {
                        return Err(SimError::UnknownInput(input.clone()));
                    }
                    if !at.is_finite() {
                        return bad("faults", "FlickerInput.at must be a number of seconds");
                    }
                }
                Fault::DropReading { reading, at } => {
                    if scen.object(reading).is_none() && scen.user_input(reading).is_none() {
                        return Err(SimError::UnknownObject(reading.clone()));
                    }
                    if !at.is_finite() {
                        return bad("faults", "DropReading.at must be a number of seconds");
                    }
                }
            }
        }
        Ok(())
    }
}

/// One step's sensor reading.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Reading {
    pub poses: Poses,
    /// Objects and inputs left out of `poses` in this reading.
    pub missing: Vec<String>,
}

/// Whether a fault timed at `at` hits the reading taken after `step`
/// steps: the first reading at or after `at`.
fn hits(at: f64, step: u64, dt: f64) -> bool {
    let first = ((at / dt) - 1e-9).ceil().max(0.0);
    first == step as f64
}

fn sample(noise: Noise, rng: &mut ChaCha8Rng) -> f64 {
    match noise {
        Noise::None => 0.0,
        Noise::Uniform { half_width } => half_width * (2.0 * rng.gen::<f64>() - 1.0),
        Noise::Gaussian { sigma } => {
            // Box-Muller; 1 - u keeps the logarithm's argument in (0, 1].
            let u1: f64 = 1.0 - rng.gen::<f64>();
            let u2: f64 = rng.gen();
            sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
    }
}

/// The reading of the true state `truth` after `step` steps.
pub(crate) fn read(
    scen: &Scenario,
    truth: &Poses,
    options: &SimOptions,
    rng: &mut ChaCha8Rng,
    step: u64,
    dt: f64,
) -> Reading {
    let dropped = |name: &str| {
        options
            .faults
            .iter()
            .any(|f| matches!(f, Fault::DropReading { reading, at } if reading == name && hits(*at, step, dt)))
    };
    let mut out = Reading { poses: Poses { ee: truth.ee.clone(), ..Poses::default() }, missing: Vec::new() };
    for o in &scen.objects {
        let Some(p) = truth.objects.get(&o.name) else { continue };
        let noisy: Vec<f64> = p.iter().map(|c| c + sample(options.noise, rng)).collect();
        let lost = options.dropout > 0.0 && rng.gen::<f64>() < options.dropout;
        if lost || dropped(&o.name) {
            out.missing.push(o.name.clone());
        } else {
            out.poses.objects.insert(o.name.clone(), noisy);
        }
    }
    for u in &scen.user_inputs {
        let Some(&v) = truth.user_inputs.get(&u.name) else { continue };
        let flicker = options
            .faults
            .iter()
            .any(|f| matches!(f, Fault::FlickerInput { input, at } if *input == u.name && hits(*at, step, dt)));
        if dropped(&u.name) {
            out.missing.push(u.name.clone());
        } else {
            out.poses.user_inputs.insert(u.name.clone(), v != flicker);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn a_timed_fault_hits_exactly_one_reading() {
        let dt = 0.1;
        let hit: Vec<u64> = (0..40).filter(|&k| hits(1.0, k, dt)).collect();
        assert_eq!(hit, vec![10]);
        let hit: Vec<u64> = (0..40).filter(|&k| hits(1.05, k, dt)).collect();
        assert_eq!(hit, vec![11]);
        assert_eq!((0..5).filter(|&k| hits(-3.0, k, dt)).collect::<Vec<_>>(), vec![0]);
    }

    #[test]
    fn noise_has_the_asked_spread() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let g: Vec<f64> = (0..n).map(|_| sample(Noise::Gaussian { sigma: 0.5 }, &mut rng)).collect();
        let mean = g.iter().sum::<f64>() / n as f64;
        let var = g.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.02 && (var.sqrt() - 0.5).abs() < 0.02, "mean {mean}, sd {}", var.sqrt());
        let u: Vec<f64> = (0..n).map(|_| sample(Noise::Uniform { half_width: 0.2 }, &mut rng)).collect();
        assert!(u.iter().all(|x| x.abs() <= 0.2));
        assert!(u.iter().any(|x| *x > 0.19) && u.iter().any(|x| *x < -0.19));
        assert_eq!(sample(Noise::None, &mut rng), 0.0);
    }
}
