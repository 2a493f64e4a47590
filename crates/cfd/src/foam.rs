//! OpenFOAM dictionary text: headers and the blockMeshDict of a [`BlockMesh`].
//! Numbers are written in Rust's shortest round-trip form, so the same input gives the
//! same bytes.

use crate::mesh::{BlockMesh, Grading, Patch};
use std::fmt::Write;

/// The `FoamFile` header of a dictionary.
pub fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "/* Written by phsv cfd: deflector-jet first stage, 2-D section. */\n\
         FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       {class};\n    location    \"{location}\";\n    object      {object};\n}}\n\n"
    )
}

/// A number as OpenFOAM reads it.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:e}")
    }
}

/// A direction's grading: the expansion ratio of a single segment, or blockMesh's
/// multi-grading `((fraction cells expansion) ...)`; `None` for uniform cells.
fn grading(g: &Grading) -> Option<String> {
    match g.0.as_slice() {
        [s] if s.expansion.to_bits() == 1f64.to_bits() => None,
        [s] => Some(num(s.expansion)),
        segs => Some(format!(
            "({})",
            segs.iter()
                .map(|s| format!("({} {} {})", num(s.fraction), s.cells, num(s.expansion)))
                .collect::<Vec<_>>()
                .join(" ")
        )),
    }
}

/// `system/blockMeshDict`.
pub fn block_mesh_dict(m: &BlockMesh) -> String {
    let mut s = header("dictionary", "system", "blockMeshDict");
    let n = m.vertices.len();
    s.push_str("scale 1;\n\nvertices\n(\n");
    for z in [0.0, m.depth] {
        for (k, v) in m.vertices.iter().enumerate() {
            let _ = writeln!(
                s,
                "    ({} {} {}) // {}",
                num(v[0]),
                num(v[1]),
                num(z),
                k + if z == 0.0 { 0 } else { n }
            );
        }
    }
    s.push_str(");\n\nblocks\n(\n");
    for b in &m.blocks {
        let c = b.corners;
        let _ = writeln!(
            s,
            "    hex ({} {} {} {} {} {} {} {}) ({} {} 1) simpleGrading ({} {} 1)",
            c[0],
            c[1],
            c[2],
            c[3],
            c[0] + n,
            c[1] + n,
            c[2] + n,
            c[3] + n,
            b.cells[0],
            b.cells[1],
            grading(&b.grading[0]).unwrap_or_else(|| "1e0".into()),
            grading(&b.grading[1]).unwrap_or_else(|| "1".into()),
        );
    }
    s.push_str(");\n\nedges\n(\n);\n\nboundary\n(\n");
    for patch in Patch::ALL {
        let Some(faces) = m.faces.get(&patch) else {
            continue;
        };
        let kind = if patch.is_wall() { "wall" } else { "patch" };
        let _ = writeln!(
            s,
            "    {}\n    {{\n        type {kind};\n        faces\n        (",
            patch.name()
        );
        for f in faces {
            // Outward normal: (a -> b) runs counter-clockwise round the block.
            let _ = writeln!(
                s,
                "            ({} {} {} {})",
                f[0],
                f[1],
                f[1] + n,
                f[0] + n
            );
        }
        s.push_str("        );\n    }\n");
    }
    // The planes z = 0 and z = d: the 2-D section's empty patch.
    s.push_str("    frontAndBack\n    {\n        type empty;\n        faces\n        (\n");
    for b in &m.blocks {
        let c = b.corners;
        let _ = writeln!(s, "            ({} {} {} {})", c[0], c[3], c[2], c[1]);
        let _ = writeln!(
            s,
            "            ({} {} {} {})",
            c[0] + n,
            c[1] + n,
            c[2] + n,
            c[3] + n
        );
    }
    s.push_str("        );\n    }\n);\n\nmergePatchPairs\n(\n);\n");
    s
}
