//! The calibration's data files: the points as CSV and HDF5.

use super::{errors_figure, quantity_figures};
use crate::ReportError;
use phsv_calibrate::Calibration;

type Result<T> = std::result::Result<T, ReportError>;

/// The points table as CSV (text columns quoted).
pub fn points_csv(c: &Calibration) -> String {
    let mut s = String::from(
        "id,quantity,unit,supply_pressure_pa,amplitude_v,measured,sigma,calibrated,uncalibrated,used_for_fit,error_percent,uncalibrated_error_percent\n",
    );
    let q = |t: &str| format!("\"{}\"", t.replace('"', "\"\""));
    for p in &c.points {
        s.push_str(&format!(
            "{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e},{:e}\n",
            q(&p.id),
            q(&p.quantity),
            q(&p.unit),
            p.supply_pressure_pa,
            p.amplitude_v,
            p.measured,
            p.sigma,
            p.calibrated,
            p.uncalibrated,
            u8::from(p.used_for_fit),
            p.error_percent,
            p.uncalibrated_error_percent
        ));
    }
    s
}

/// The points table as HDF5: one vector per column (`units` attributes), the ids and
/// quantities as attributes of `/points` (one per line).
pub fn points_h5(c: &Calibration) -> Result<Vec<u8>> {
    let mut w = phsv_io::h5::Writer::new();
    let col = |f: &dyn Fn(&phsv_calibrate::calibrate::PointResult) -> f64| {
        c.points.iter().map(f).collect::<Vec<f64>>()
    };
    w.vector(
        "points/supply_pressure",
        &col(&|p| p.supply_pressure_pa),
        "Pa",
    )
    .vector("points/amplitude", &col(&|p| p.amplitude_v), "V")
    .vector(
        "points/measured",
        &col(&|p| p.measured),
        "SI unit of each quantity (see points/unit)",
    )
    .vector(
        "points/sigma",
        &col(&|p| p.sigma),
        "SI unit of each quantity",
    )
    .vector(
        "points/calibrated",
        &col(&|p| p.calibrated),
        "SI unit of each quantity",
    )
    .vector(
        "points/uncalibrated",
        &col(&|p| p.uncalibrated),
        "SI unit of each quantity",
    )
    .vector(
        "points/used_for_fit",
        &col(&|p| f64::from(u8::from(p.used_for_fit))),
        "1 = fitted",
    )
    .vector("points/error", &col(&|p| p.error_percent), "%")
    .vector(
        "points/uncalibrated_error",
        &col(&|p| p.uncalibrated_error_percent),
        "%",
    );
    let join = |f: &dyn Fn(&phsv_calibrate::calibrate::PointResult) -> String| {
        c.points.iter().map(f).collect::<Vec<_>>().join("\n")
    };
    w.attr("points", "id", &join(&|p| p.id.clone()))
        .attr("points", "quantity", &join(&|p| p.quantity.clone()))
        .attr("points", "unit", &join(&|p| p.unit.clone()))
        .attr("", "mechanism", &c.mechanism.name)
        .attr("", "measurements", &c.measurements);
    for (k, v) in &c.parameters {
        w.vector(&format!("parameters/{}", k.replace('.', "__")), &[*v], k);
    }
    Ok(w.to_bytes()?)
}

/// Every file `phsv calibrate` writes beside the calibrated parameters: the figures
/// (SVG) and their data (CSV, HDF5), `(file name, bytes)`.
pub fn files(c: &Calibration) -> Result<Vec<(String, Vec<u8>)>> {
    let mut out = vec![
        (
            "calibration-errors.svg".to_string(),
            errors_figure(c)?.into_bytes(),
        ),
        (
            "calibration-points.csv".to_string(),
            points_csv(c).into_bytes(),
        ),
        ("calibration.h5".to_string(), points_h5(c)?),
    ];
    for (name, svg) in quantity_figures(c)? {
        out.push((name, svg.into_bytes()));
    }
    Ok(out)
}
