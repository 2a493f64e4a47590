//! The vortex figures' data (the library's SI values, one column per quantity).

use super::DataTable;

/// A characteristic: conventional (control flow m³/s → engine flow m³/s) or rotary
/// (chamber angle deg → engine flow m³/s).
pub fn characteristic(rotary: bool, c: &[(f64, f64)]) -> DataTable {
    let y: Vec<f64> = c.iter().map(|p| p.1).collect();
    if rotary {
        DataTable::new("rotary vortex valve: engine flow against chamber angle")
            .col("chamber_angle_deg", "deg", c.iter().map(|p| p.0).collect())
            .col("engine_flow_m3_s", "m^3/s", y)
    } else {
        DataTable::new("conventional vortex valve: engine flow against control flow")
            .col(
                "control_flow_m3_s",
                "m^3/s",
                c.iter().map(|p| p.0).collect(),
            )
            .col("engine_flow_m3_s", "m^3/s", y)
    }
}

/// `phsv vortex compare` in long form: `curve` 0 conventional (x: control flow), 1
/// rotary (x: chamber angle), 2… the outlet study at each chamber angle (x: outlet
/// pressure difference).
pub fn compare(
    conventional: &[(f64, f64)],
    rotary: &[(f64, f64)],
    outlet: &[(f64, Vec<(f64, f64)>)],
) -> DataTable {
    let nan = |n: usize| vec![f64::NAN; n];
    let mut t = DataTable::new(
        "vortex valves: curve 0 conventional (control_flow_m3_s), 1 rotary (chamber_angle_deg), 2.. rotary outlet study at chamber_angle_deg (outlet_difference_pa); columns not on a curve's x axis are NaN",
    );
    let mut add = |k: usize, q: Vec<f64>, angle: Vec<f64>, dp: Vec<f64>, y: Vec<f64>| {
        let n = y.len();
        t.extend(
            DataTable::default()
                .col("curve", "1", vec![k as f64; n])
                .col("control_flow_m3_s", "m^3/s", q)
                .col("chamber_angle_deg", "deg", angle)
                .col("outlet_difference_pa", "Pa", dp)
                .col("engine_flow_m3_s", "m^3/s", y),
        );
    };
    let n = conventional.len();
    add(
        0,
        conventional.iter().map(|p| p.0).collect(),
        nan(n),
        nan(n),
        conventional.iter().map(|p| p.1).collect(),
    );
    let n = rotary.len();
    add(
        1,
        nan(n),
        rotary.iter().map(|p| p.0).collect(),
        nan(n),
        rotary.iter().map(|p| p.1).collect(),
    );
    for (k, (angle, pts)) in outlet.iter().enumerate() {
        let n = pts.len();
        add(
            2 + k,
            nan(n),
            vec![*angle; n],
            pts.iter().map(|p| p.0).collect(),
            pts.iter().map(|p| p.1).collect(),
        );
    }
    t
}
