//! The multi-block structured mesh of a [`Section`] for OpenFOAM's `blockMesh`.
//!
//! Each layer of the section (nozzle, upper chamber, slot, lower chamber, receivers,
//! loop) is cut into columns at every feature edge; the cuts are carried through every
//! face two layers share, so the blocks meet face to face (the slot's columns are the
//! straight lines between matching points on its inlet and outlet). A column's cell
//! count is `refinement × max(1, round(width / cell_size))`, the same for every block a
//! column line runs through, so levels 1, 2, 4 refine every block by exactly 2.
//! Feature edges that coincide within 1e-12 m are one edge; edges closer than a
//! twentieth of a cell but not coincident are refused (they would make sliver cells).

use crate::CfdError;
use crate::geometry::Section;
use crate::settings::Mesh;
use std::collections::BTreeMap;

/// Edges closer than this are the same edge, m.
const SAME: f64 = 1e-12;

/// Boundary patches of the section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Patch {
    /// Nozzle inlet, supply pressure.
    Inlet,
    /// Return boundaries of both chambers, return pressure.
    Return,
    /// Every face of the deflector: slot walls, upper and lower faces.
    Deflector,
    /// Nozzle walls and the nozzle plate.
    Nozzle,
    /// Receiver face, splitter, receiver and loop walls.
    Receivers,
}

impl Patch {
    /// OpenFOAM patch name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Inlet => "inlet",
            Self::Return => "return",
            Self::Deflector => "deflector",
            Self::Nozzle => "nozzle",
            Self::Receivers => "receivers",
        }
    }
    /// Whether it is a wall.
    pub fn is_wall(self) -> bool {
        matches!(self, Self::Deflector | Self::Nozzle | Self::Receivers)
    }
    /// All patches, in dictionary order.
    pub const ALL: [Patch; 5] = [
        Self::Inlet,
        Self::Return,
        Self::Deflector,
        Self::Nozzle,
        Self::Receivers,
    ];
}

/// One segment of a block edge's grading (blockMesh multi-grading): a fraction of the
/// edge's length, its cells and their expansion ratio (last cell over first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Fraction of the edge length.
    pub fraction: f64,
    /// Cells.
    pub cells: usize,
    /// Last cell over first.
    pub expansion: f64,
}

/// The cell distribution along one block direction: segments, first to last.
#[derive(Debug, Clone, PartialEq)]
pub struct Grading(pub Vec<Segment>);

impl Grading {
    fn uniform(cells: usize) -> Self {
        Self(vec![Segment {
            fraction: 1.0,
            cells,
            expansion: 1.0,
        }])
    }
    /// Cells along the edge.
    pub fn cells(&self) -> usize {
        self.0.iter().map(|s| s.cells).sum()
    }
    /// The same distribution with every segment's cells times `r` and its expansion kept
    /// (a geometrically similar refinement: every cell splits into about `r`).
    fn refined(&self, r: usize) -> Self {
        Self(
            self.0
                .iter()
                .map(|s| Segment {
                    cells: s.cells * r,
                    ..*s
                })
                .collect(),
        )
    }
    /// The distribution read from the other end.
    fn reversed(&self) -> Self {
        Self(
            self.0
                .iter()
                .rev()
                .map(|s| Segment {
                    expansion: 1.0 / s.expansion,
                    ..*s
                })
                .collect(),
        )
    }
    /// The cell widths of an edge of length `w`, first to last (blockMesh's rule: a
    /// geometric series in each segment).
    pub fn widths(&self, w: f64) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.cells());
        for s in &self.0 {
            let len = s.fraction * w;
            if s.cells == 1 || (s.expansion - 1.0).abs() < 1e-12 {
                out.extend(std::iter::repeat_n(len / s.cells as f64, s.cells));
                continue;
            }
            let q = s.expansion.powf(1.0 / (s.cells - 1) as f64);
            let first = len * (q - 1.0) / (q.powi(s.cells as i32) - 1.0);
            out.extend((0..s.cells).map(|k| first * q.powi(k as i32)));
        }
        out
    }
}

/// Cells of a geometric series from `first` growing by `q` until a cell reaches `cap`:
/// (cells, length covered).
fn growth(first: f64, cap: f64, q: f64) -> (usize, f64) {
    let n = ((cap / first).ln() / q.ln()).ceil().max(1.0) as usize;
    (n, first * (q.powi(n as i32) - 1.0) / (q - 1.0))
}

/// Cells of a geometric series from `first` growing by `q` that covers `len`.
fn cover(first: f64, len: f64, q: f64) -> usize {
    ((1.0 + len * (q - 1.0) / first).ln() / q.ln())
        .ceil()
        .max(1.0) as usize
}

/// Refinement-1 distribution across an edge of length `w` bounded at both ends by walls or
/// feature edges: cells of `wall` at each end growing by `q` to the core size `h`
/// (inflation layers), then uniform cells of about the last layer's size (within a factor
/// 1.5); uniform `h` when `wall` is 0. An edge too short for a core is two series
/// meeting in the middle.
fn two_sided(w: f64, h: f64, wall: f64, q: f64) -> Grading {
    if wall <= 0.0 {
        return Grading::uniform(((w / h).round() as usize).max(1));
    }
    let (n, len) = growth(wall, h, q);
    let e = q.powi(n as i32 - 1);
    let last = wall * e;
    let core = w - 2.0 * len;
    if core >= last {
        let nc = ((core / last).round() as usize).max(1);
        let f = len / w;
        return Grading(vec![
            Segment {
                fraction: f,
                cells: n,
                expansion: e,
            },
            Segment {
                fraction: 1.0 - 2.0 * f,
                cells: nc,
                expansion: 1.0,
            },
            Segment {
                fraction: f,
                cells: n,
                expansion: 1.0 / e,
            },
        ]);
    }
    let n = cover(wall, w / 2.0, q);
    let e = q.powi(n as i32 - 1);
    Grading(vec![
        Segment {
            fraction: 0.5,
            cells: n,
            expansion: e,
        },
        Segment {
            fraction: 0.5,
            cells: n,
            expansion: 1.0 / e,
        },
    ])
}

/// Refinement-1 distribution of an outer chamber column of width `w`, fine at its inner
/// end (first cell `wall`, or `h` without inflation layers) and growing by `q` towards
/// the return boundary to `cap`, then uniform; first cell at the start of the edge.
fn one_sided(w: f64, h: f64, wall: f64, q: f64, cap: f64) -> Grading {
    if wall <= 0.0 {
        // The mesh without inflation layers: one geometric series of total ratio `cap / h`.
        return Grading(vec![Segment {
            fraction: 1.0,
            cells: base_cells(w, h, true, cap / h),
            expansion: cap / h,
        }]);
    }
    let (n, len) = growth(wall, cap, q);
    let last = wall * q.powi(n as i32 - 1);
    if w - len >= last {
        let nu = (((w - len) / last).round() as usize).max(1);
        return Grading(vec![
            Segment {
                fraction: len / w,
                cells: n,
                expansion: q.powi(n as i32 - 1),
            },
            Segment {
                fraction: 1.0 - len / w,
                cells: nu,
                expansion: 1.0,
            },
        ]);
    }
    let n = cover(wall, w, q);
    Grading(vec![Segment {
        fraction: 1.0,
        cells: n,
        expansion: q.powi(n as i32 - 1),
    }])
}

/// One hexahedral block: corners counter-clockwise from bottom-left, cells, grading.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// Vertex indices (bottom-left, bottom-right, top-right, top-left) in the z = 0 plane.
    pub corners: [usize; 4],
    /// Cells along x and y.
    pub cells: [usize; 2],
    /// Cell distribution along x and along y.
    pub grading: [Grading; 2],
}

/// A blockMesh topology in the plane, extruded by `depth`.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockMesh {
    /// Vertices in the z = 0 plane (the z = depth copies follow in the dictionary).
    pub vertices: Vec<[f64; 2]>,
    /// Blocks.
    pub blocks: Vec<Block>,
    /// Boundary faces by patch: vertex pairs in the block's counter-clockwise order.
    pub faces: BTreeMap<Patch, Vec<[usize; 2]>>,
    /// Extrusion depth, m.
    pub depth: f64,
    /// Narrowest column, m.
    pub min_width: f64,
}

impl BlockMesh {
    /// Cells of the mesh.
    pub fn cells(&self) -> usize {
        self.blocks.iter().map(|b| b.cells[0] * b.cells[1]).sum()
    }

    /// Area of the section, m^2 (shoelace formula over the blocks).
    pub fn area(&self) -> f64 {
        self.blocks
            .iter()
            .map(|b| {
                let c = b.corners.map(|i| self.vertices[i]);
                0.5 * (0..4)
                    .map(|k| {
                        let (p, q) = (c[k], c[(k + 1) % 4]);
                        p[0] * q[1] - q[0] * p[1]
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    /// Representative cell size `sqrt(area / cells)`, m (Celik et al. 2008).
    pub fn cell_size(&self) -> f64 {
        (self.area() / self.cells() as f64).sqrt()
    }
}

/// One column of a layer: bottom edge `[bl, br]` at `y0`, top edge `[tl, tr]` at `y1`.
#[derive(Debug, Clone, Copy)]
struct Column {
    layer: usize,
    bl: f64,
    br: f64,
    tl: f64,
    tr: f64,
    /// Outermost column of a chamber, graded towards the return boundary (+1 right, -1 left).
    graded: i8,
}

/// Columns between consecutive breaks of `v` in `layer`; `grade_left`/`grade_right`
/// grade the first/last towards the return boundary.
fn span(cols: &mut Vec<Column>, layer: usize, v: &[f64], grade_left: bool, grade_right: bool) {
    let n = v.len();
    for k in 0..n.saturating_sub(1) {
        let graded = if grade_left && k == 0 {
            -1
        } else if grade_right && k == n - 2 {
            1
        } else {
            0
        };
        cols.push(Column {
            layer,
            bl: v[k],
            br: v[k + 1],
            tl: v[k],
            tr: v[k + 1],
            graded,
        });
    }
}

/// Canonical x values: a value within [`SAME`] of a known one is that one.
#[derive(Default)]
struct Canon(Vec<f64>);

impl Canon {
    fn get(&mut self, x: f64) -> f64 {
        match self.0.iter().find(|&&v| (v - x).abs() < SAME) {
            Some(&v) => v,
            None => {
                self.0.push(x);
                x
            }
        }
    }
}

fn sorted(v: &mut Vec<f64>) {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| a.to_bits() == b.to_bits());
}

/// Breaks inside the open interval `(lo, hi)`.
fn inside(v: &[f64], lo: f64, hi: f64) -> impl Iterator<Item = f64> + '_ {
    v.iter()
        .copied()
        .filter(move |&x| x > lo + SAME && x < hi - SAME)
}

fn check_slivers(layer: &str, v: &[f64], min: f64, x_d: f64) -> Result<f64, CfdError> {
    let mut narrowest = f64::INFINITY;
    for w in v.windows(2) {
        let gap = w[1] - w[0];
        if gap < min {
            return Err(CfdError::Geometry {
                key: "x_d".into(),
                value: x_d,
                rule: format!(
                    "in the {layer}, feature edges at x = {:e} m and {:e} m are {gap:e} m apart, closer than a twentieth of a cell ({min:e} m) but not the same: move x_d by a few µm",
                    w[0], w[1]
                ),
            });
        }
        narrowest = narrowest.min(gap);
    }
    Ok(narrowest)
}

/// Cells of a column of width `w` with the smallest cell about `h` (graded: geometric
/// growth to `g` times the first cell).
fn base_cells(w: f64, h: f64, graded: bool, g: f64) -> usize {
    if !graded || g <= 1.0 {
        return ((w / h).round() as usize).max(1);
    }
    // n cells with ratio q = g^(1/(n-1)): first cell = w (q - 1) / (q^n - 1).
    let mut n = 1usize;
    while n < 100_000 {
        let q = g.powf(1.0 / (n.max(2) - 1) as f64);
        let first = if n == 1 {
            w
        } else {
            w * (q - 1.0) / (q.powi(n as i32) - 1.0)
        };
        if first <= 1.5 * h {
            break;
        }
        n += 1;
    }
    n
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The block mesh of a section.
pub fn block_mesh(sec: &Section, m: &Mesh) -> Result<BlockMesh, CfdError> {
    let lv = sec.levels();
    let x_d = sec.x_d;
    let mut c = Canon::default();
    let xw = c.get(sec.half_width);
    let xn = c.get(sec.jet_width / 2.0);
    let sp = c.get(sec.splitter_width / 2.0);
    let ro = c.get(sec.receiver_outer());
    let (nxw, nxn, nsp, nro) = (c.get(-xw), c.get(-xn), c.get(-sp), c.get(-ro));
    let (gil, gir) = (
        c.get(x_d - sec.slot_inlet_width / 2.0),
        c.get(x_d + sec.slot_inlet_width / 2.0),
    );
    let (gol, gor) = (
        c.get(x_d - sec.slot_width / 2.0),
        c.get(x_d + sec.slot_width / 2.0),
    );
    // Plate ends; at the return boundaries when the plate reaches them.
    let (pl, pr) = match sec.deflector_half_width {
        Some(hw) => (c.get(x_d - hw), c.get(x_d + hw)),
        None => (nxw, xw),
    };
    let mut upper = vec![nxw, nxn, xn, xw, gil, gir, pl, pr];
    let mut lower = vec![nxw, nro, nsp, sp, ro, xw, gol, gor, pl, pr];
    sorted(&mut upper);
    sorted(&mut lower);
    // Slot lines: (xi, top, bottom), exact at the end that defines them.
    let mut lines: Vec<(f64, f64, f64)> = vec![(0.0, gil, gol), (1.0, gir, gor)];
    for t in inside(&upper, gil, gir).collect::<Vec<_>>() {
        let xi = (t - gil) / (gir - gil);
        lines.push((xi, t, c.get(gol + xi * (gor - gol))));
    }
    for b in inside(&lower, gol, gor).collect::<Vec<_>>() {
        let xi = (b - gol) / (gor - gol);
        if lines.iter().all(|l| (l.0 - xi).abs() > 1e-9) {
            lines.push((xi, c.get(gil + xi * (gir - gil)), b));
        }
    }
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    upper.extend(lines.iter().map(|l| l.1));
    lower.extend(lines.iter().map(|l| l.2));
    // Beyond the plate the gaps are one chamber: they share their breaks there.
    let outside = |x: &f64| *x < pl || *x > pr;
    let (u_out, l_out): (Vec<f64>, Vec<f64>) = (
        upper.iter().copied().filter(outside).collect(),
        lower.iter().copied().filter(outside).collect(),
    );
    upper.extend(l_out);
    lower.extend(u_out);
    sorted(&mut upper);
    sorted(&mut lower);
    let min = m.cell_size_m / 20.0;
    let mut min_width = check_slivers("upper chamber", &upper, min, x_d)?;
    min_width = min_width.min(check_slivers("lower chamber", &lower, min, x_d)?);
    let nozzle: Vec<f64> = upper
        .iter()
        .copied()
        .filter(|&x| x >= nxn && x <= xn)
        .collect();
    let in_receiver = |x: f64| (x >= nro && x <= nsp) || (x >= sp && x <= ro);
    let recv: Vec<f64> = lower.iter().copied().filter(|&x| in_receiver(x)).collect();

    // Layers bottom to top: 0 loop, 1 receivers, 2 lower chamber, 3 slot, 4 upper, 5 nozzle.
    let ys = [
        lv.loop_bottom,
        lv.receiver_bottom,
        lv.receiver_face,
        lv.deflector_bottom,
        lv.deflector_top,
        lv.nozzle_exit,
        lv.nozzle_inlet,
    ];
    let mut cols: Vec<Column> = Vec::new();
    let mut loop_v = recv.clone();
    sorted(&mut loop_v);
    span(&mut cols, 0, &loop_v, false, false);
    let ra: Vec<f64> = recv.iter().copied().filter(|&x| x >= sp).collect();
    let rb: Vec<f64> = recv.iter().copied().filter(|&x| x <= nsp).collect();
    span(&mut cols, 1, &rb, false, false);
    span(&mut cols, 1, &ra, false, false);
    span(&mut cols, 2, &lower, true, true);
    let side_l: Vec<f64> = lower.iter().copied().filter(|&x| x <= pl).collect();
    let side_r: Vec<f64> = lower.iter().copied().filter(|&x| x >= pr).collect();
    // (A single break: the plate reaches the boundary, no chamber beside it.)
    span(&mut cols, 3, &side_l, true, false);
    for w in lines.windows(2) {
        cols.push(Column {
            layer: 3,
            bl: w[0].2,
            br: w[1].2,
            tl: w[0].1,
            tr: w[1].1,
            graded: 0,
        });
    }
    span(&mut cols, 3, &side_r, false, true);
    span(&mut cols, 4, &upper, true, true);
    span(&mut cols, 5, &nozzle, false, false);

    // Link columns through shared faces; a linked group has one cell count.
    let key = |y: usize, l: f64, r: f64| (y, l.to_bits(), r.to_bits());
    let mut by_bottom: BTreeMap<(usize, u64, u64), usize> = BTreeMap::new();
    for (i, col) in cols.iter().enumerate() {
        by_bottom.insert(key(col.layer, col.bl, col.br), i);
    }
    let mut parent: Vec<usize> = (0..cols.len()).collect();
    let mut open_top = vec![false; cols.len()];
    let mut open_bottom = vec![false; cols.len()];
    for i in 0..cols.len() {
        let col = cols[i];
        if let Some(&j) = by_bottom.get(&key(col.layer + 1, col.tl, col.tr)) {
            open_top[i] = true;
            open_bottom[j] = true;
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            parent[a] = b;
        }
    }
    let h = m.cell_size_m;
    let (wall, q) = (m.wall_cell_m, m.wall_growth);
    // The distribution of a column (refinement 1), oriented left to right.
    let column_grading = |col: &Column| {
        let w = (col.br - col.bl).max(col.tr - col.tl);
        match col.graded {
            0 => two_sided(w, h, wall, q),
            g => {
                let d = one_sided(w, h, wall, q, m.outer_grading * h);
                if g > 0 { d } else { d.reversed() }
            }
        }
    };
    // A linked group has one distribution: that of its member with the most cells.
    let mut group: BTreeMap<usize, Grading> = BTreeMap::new();
    for (i, col) in cols.iter().enumerate() {
        let d = column_grading(col);
        let g = find(&mut parent, i);
        match group.get(&g) {
            Some(cur) if cur.cells() >= d.cells() => {}
            _ => {
                group.insert(g, d);
            }
        }
    }
    let r = m.refinement as usize;
    let layer_grading: Vec<Grading> = (0..6)
        .map(|l| two_sided(ys[l + 1] - ys[l], h, wall, q).refined(r))
        .collect();
    let col_grading: Vec<Grading> = (0..cols.len())
        .map(|i| group[&find(&mut parent, i)].refined(r))
        .collect();
    let cells: usize = (0..cols.len())
        .map(|i| col_grading[i].cells() * layer_grading[cols[i].layer].cells())
        .sum();
    if cells > m.max_cells {
        return Err(CfdError::TooLarge {
            cells,
            limit: m.max_cells,
        });
    }

    let mut vertices: Vec<[f64; 2]> = Vec::new();
    let mut index: BTreeMap<(u64, u64), usize> = BTreeMap::new();
    let mut vid = |x: f64, y: f64| -> usize {
        *index.entry((x.to_bits(), y.to_bits())).or_insert_with(|| {
            vertices.push([x, y]);
            vertices.len() - 1
        })
    };
    let mut blocks = Vec::new();
    let mut faces: BTreeMap<Patch, Vec<[usize; 2]>> = BTreeMap::new();
    for i in 0..cols.len() {
        let col = cols[i];
        let (y0, y1) = (ys[col.layer], ys[col.layer + 1]);
        let v = [
            vid(col.bl, y0),
            vid(col.br, y0),
            vid(col.tr, y1),
            vid(col.tl, y1),
        ];
        let (gx, gy) = (col_grading[i].clone(), layer_grading[col.layer].clone());
        blocks.push(Block {
            corners: v,
            cells: [gx.cells(), gy.cells()],
            grading: [gx, gy],
        });
        // Side neighbours: the previous/next column of the same layer sharing the edge.
        let left_open = cols.iter().any(|o| {
            o.layer == col.layer
                && o.br.to_bits() == col.bl.to_bits()
                && o.tr.to_bits() == col.tl.to_bits()
        });
        let right_open = cols.iter().any(|o| {
            o.layer == col.layer
                && o.bl.to_bits() == col.br.to_bits()
                && o.tl.to_bits() == col.tr.to_bits()
        });
        let side_patch = |x: f64| {
            if x.to_bits() == xw.to_bits() || x.to_bits() == nxw.to_bits() {
                return Patch::Return;
            }
            match col.layer {
                3 => Patch::Deflector,
                5 => Patch::Nozzle,
                _ => Patch::Receivers,
            }
        };
        let bottom_patch = match col.layer {
            4 => Patch::Deflector,
            5 => Patch::Inlet, // never: the nozzle's bottom is open
            _ => Patch::Receivers,
        };
        let top_patch = match col.layer {
            2 => Patch::Deflector,
            4 => Patch::Nozzle,
            5 => Patch::Inlet,
            _ => Patch::Receivers,
        };
        if !open_bottom[i] {
            faces.entry(bottom_patch).or_default().push([v[0], v[1]]);
        }
        if !right_open {
            faces
                .entry(side_patch(col.br))
                .or_default()
                .push([v[1], v[2]]);
        }
        if !open_top[i] {
            faces.entry(top_patch).or_default().push([v[2], v[3]]);
        }
        if !left_open {
            faces
                .entry(side_patch(col.bl))
                .or_default()
                .push([v[3], v[0]]);
        }
    }
    for w in [&nozzle, &recv, &loop_v] {
        for k in w.windows(2) {
            min_width = min_width.min(k[1] - k[0]);
        }
    }
    Ok(BlockMesh {
        vertices,
        blocks,
        faces,
        depth: sec.depth,
        min_width,
    })
}
