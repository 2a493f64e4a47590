//! Warnings for answers the model gives but cannot stand behind as a measurement would:
//! a drive beyond the valve's rating, or a fitted law applied outside its data. A
//! warning never changes a result; the commands print it on stderr and list it under
//! `warnings` in their JSON.

use crate::model::ValveModel;
use phsv_params::HysteresisModel;
use phsv_params::display::Num;

/// Warnings for driving `model` with a demand of peak magnitude `peak_v` V:
/// * beyond the rated signal (`second_stage.rated_voltage`): the bimorph's linear piezo
///   law (Eq 1) and the rated stroke are extrapolated there (a demand beyond ten times
///   the rating is refused by [`crate::response::check_demand`]);
/// * beyond the largest input the Bouc–Wen parameters were fitted to
///   (`hysteresis.fitted_max_input_v`, written by `phsv fit`): Eq 64 is extrapolated.
///
/// Each names the key and both numbers. A 0.1 % margin keeps a drive at exactly the
/// rating (or the fitted range) quiet.
pub fn drive(model: &ValveModel, peak_v: f64) -> Vec<String> {
    let p = model.params();
    let peak = peak_v.abs();
    let mut out = Vec::new();
    let rated = p.second_stage.rated_voltage;
    if peak > 1.001 * rated {
        out.push(format!(
            "the demand {} V is {}x the rated signal (second_stage.rated_voltage = {} V): the piezo law (Eq 1) and the valve's stroke are extrapolated there",
            Num(peak),
            Num(peak / rated),
            Num(rated)
        ));
    }
    if p.hysteresis.model == HysteresisModel::BoucWen
        && let Some(fitted) = p.hysteresis.fitted_max_input_v
        && peak > 1.001 * fitted
    {
        out.push(format!(
            "the Bouc-Wen hysteresis (Eq 64) was fitted to inputs up to {} V (hysteresis.fitted_max_input_v) and is applied at {} V: its beta and gamma (1/V) are extrapolated",
            Num(fitted),
            Num(peak)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::drive;
    use crate::ValveModel;
    use phsv_params::{Source, load};

    fn model(sets: &[&str]) -> ValveModel {
        ValveModel::new(&load(&Source::Preset("mark1".into()), sets).unwrap()).unwrap()
    }

    #[test]
    fn drives_within_the_rating_and_the_fitted_range_are_quiet() {
        let m = model(&[]);
        assert!(drive(&m, 30.0).is_empty());
        assert!(drive(&m, -30.0).is_empty());
        let w = drive(&m, 300.0);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("second_stage.rated_voltage = 30 V") && w[0].contains("10x"));
    }

    #[test]
    fn a_fit_applied_beyond_its_inputs_is_named() {
        let m = model(&[
            "hysteresis.model=bouc-wen",
            "hysteresis.alpha=0.5",
            "hysteresis.beta=0.1",
            "hysteresis.gamma=0.05",
            "hysteresis.fitted_max_input_v=3.6",
        ]);
        assert!(drive(&m, 3.6).is_empty());
        let w = drive(&m, 30.0);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("hysteresis.fitted_max_input_v") && w[0].contains("3.6 V"));
    }
}
