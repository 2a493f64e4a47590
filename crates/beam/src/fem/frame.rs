//! The plane frame: elements, loads, rigid links, assembly and the sparse Cholesky solve.

use crate::BeamError;
use faer::Mat;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Par, Side};

/// One frame element between two nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// First node.
    pub i: usize,
    /// Second node.
    pub j: usize,
    /// Axial stiffness `E A`, N.
    pub ea: f64,
    /// Flexural stiffness `E I`, N m^2.
    pub ei: f64,
}

/// A nodal load in global axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NodalLoad {
    /// Node index.
    pub node: usize,
    /// Force along x, N.
    pub fx: f64,
    /// Force along y, N.
    pub fy: f64,
    /// Moment about z, N m.
    pub moment: f64,
}

/// One load case: nodal loads plus element eigen-curvatures (piezo actuation).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadCase {
    /// Nodal forces and moments.
    pub nodal: Vec<NodalLoad>,
    /// `(element, kappa)`: free curvature imposed on an element, 1/m.
    pub curvature: Vec<(usize, f64)>,
}

/// Displacements of every node for one load case.
#[derive(Debug, Clone, PartialEq)]
pub struct Displacements {
    /// `[u, v, theta]` per node.
    pub nodes: Vec<[f64; 3]>,
}

/// A plane frame: nodes, elements, clamped nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Node coordinates `[x, y]`, m.
    pub nodes: Vec<[f64; 2]>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Nodes with all three degrees of freedom fixed.
    pub clamped: Vec<usize>,
    /// Rigid links `(master, slave)`: the slave node moves with the master as a rigid
    /// body (small rotations), `u_s = u_m - theta_m dy`, `v_s = v_m + theta_m dx`,
    /// `theta_s = theta_m`. A master must not itself be a slave.
    pub rigid_links: Vec<(usize, usize)>,
}

/// Local 6×6 stiffness of a frame element rotated to global axes.
fn element_stiffness(len: f64, c: f64, s: f64, ea: f64, ei: f64) -> [[f64; 6]; 6] {
    let a = ea / len;
    let b = ei / len.powi(3);
    let l = len;
    let kl: [[f64; 6]; 6] = [
        [a, 0.0, 0.0, -a, 0.0, 0.0],
        [0.0, 12.0 * b, 6.0 * b * l, 0.0, -12.0 * b, 6.0 * b * l],
        [
            0.0,
            6.0 * b * l,
            4.0 * b * l * l,
            0.0,
            -6.0 * b * l,
            2.0 * b * l * l,
        ],
        [-a, 0.0, 0.0, a, 0.0, 0.0],
        [0.0, -12.0 * b, -6.0 * b * l, 0.0, 12.0 * b, -6.0 * b * l],
        [
            0.0,
            6.0 * b * l,
            2.0 * b * l * l,
            0.0,
            -6.0 * b * l,
            4.0 * b * l * l,
        ],
    ];
    if s == 0.0 && c > 0.0 {
        return kl;
    }
    // T: global -> local, block diagonal [[c, s, 0], [-s, c, 0], [0, 0, 1]].
    let mut t = [[0.0; 6]; 6];
    for blk in 0..2 {
        let o = 3 * blk;
        t[o][o] = c;
        t[o][o + 1] = s;
        t[o + 1][o] = -s;
        t[o + 1][o + 1] = c;
        t[o + 2][o + 2] = 1.0;
    }
    // K = T^T kl T
    let mut kt = [[0.0; 6]; 6];
    for r in 0..6 {
        for col in 0..6 {
            kt[r][col] = (0..6).map(|m| kl[r][m] * t[m][col]).sum();
        }
    }
    let mut k = [[0.0; 6]; 6];
    for r in 0..6 {
        for col in 0..6 {
            k[r][col] = (0..6).map(|m| t[m][r] * kt[m][col]).sum();
        }
    }
    k
}

/// Sparse Cholesky factor of the (scaled) stiffness matrix.
struct Factor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl Factor {
    fn new(k: &SparseColMat<usize, f64>, natural_order: bool) -> Result<Self, BeamError> {
        let n = k.nrows();
        let fail = |message: String| BeamError::NotPositiveDefinite {
            message,
            equations: n,
        };
        // Banded chains are eliminated from the far end towards the support: the Schur
        // complements then grow (no cancellation), whereas eliminating outward from the
        // clamp leaves the tip stiffness as a difference of much larger numbers.
        let fwd: Vec<usize> = (0..n).rev().collect();
        let inv = fwd.clone();
        let ordering = if natural_order {
            SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(&fwd, &inv, n))
        } else {
            SymmetricOrdering::Amd
        };
        let symbolic =
            factorize_symbolic_cholesky(k.symbolic(), Side::Upper, ordering, Default::default())
                .map_err(|e| fail(format!("{e:?}")))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let par = Par::Seq;
        let mut buf = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| fail(format!("{e:?}")))?;
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                k.as_ref(),
                Side::Upper,
                Default::default(),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map_err(|e| fail(format!("{e:?}")))?;
        Ok(Self { symbolic, values })
    }

    fn solve(&self, mut rhs: faer::MatMut<'_, f64>) {
        let par = Par::Seq;
        let mut buf = MemBuffer::new(
            self.symbolic
                .solve_in_place_scratch::<f64>(rhs.ncols(), par),
        );
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            par,
            MemStack::new(&mut buf),
        );
    }
}

/// Each global DOF as a combination of equations: `[(equation, coefficient)]`; empty
/// when clamped. Slave DOFs of rigid links are combinations of their master's.
type DofMap = Vec<Combo>;

/// A degree of freedom as at most two weighted equations (a slave translation is its
/// master's translation plus the master's rotation times a lever arm).
#[derive(Debug, Clone, Copy, Default)]
struct Combo {
    len: usize,
    terms: [(usize, f64); 2],
}

impl Combo {
    fn one(e: usize) -> Self {
        Self {
            len: 1,
            terms: [(e, 1.0), (0, 0.0)],
        }
    }
    fn as_slice(&self) -> &[(usize, f64)] {
        &self.terms[..self.len]
    }
    /// `a + c * b` for single-term (or empty) `a`, `b`.
    fn plus(a: Combo, b: Combo, c: f64) -> Self {
        let mut out = a;
        for &(e, w) in b.as_slice() {
            out.terms[out.len] = (e, w * c);
            out.len += 1;
        }
        out
    }
}

fn dof_map(frame: &Frame) -> Result<(DofMap, usize), BeamError> {
    let nn = frame.nodes.len();
    let mut fixed = vec![false; nn];
    for &c in &frame.clamped {
        if c >= nn {
            return Err(BeamError::Mesh {
                message: format!("clamped node {c} of {nn}"),
            });
        }
        fixed[c] = true;
    }
    let mut master = vec![None; nn];
    for &(m, sl) in &frame.rigid_links {
        if m >= nn || sl >= nn || m == sl {
            return Err(BeamError::Mesh {
                message: format!("rigid link {m} -> {sl} of {nn} nodes"),
            });
        }
        master[sl] = Some(m);
    }
    for &(m, _) in &frame.rigid_links {
        if master[m].is_some() {
            return Err(BeamError::Mesh {
                message: format!("rigid-link master {m} is itself a slave"),
            });
        }
    }
    let mut map: DofMap = vec![Combo::default(); 3 * nn];
    let mut n = 0;
    for node in 0..nn {
        if !fixed[node] && master[node].is_none() {
            for d in 0..3 {
                map[3 * node + d] = Combo::one(n);
                n += 1;
            }
        }
    }
    for node in 0..nn {
        if let Some(m) = master[node] {
            if fixed[node] {
                continue;
            }
            let dx = frame.nodes[node][0] - frame.nodes[m][0];
            let dy = frame.nodes[node][1] - frame.nodes[m][1];
            let (mu, mv, mt) = (map[3 * m], map[3 * m + 1], map[3 * m + 2]);
            map[3 * node] = Combo::plus(mu, mt, -dy);
            map[3 * node + 1] = Combo::plus(mv, mt, dx);
            map[3 * node + 2] = mt;
        }
    }
    Ok((map, n))
}

impl Frame {
    fn check(&self) -> Result<(), BeamError> {
        let nn = self.nodes.len();
        if self.clamped.is_empty() {
            return Err(BeamError::Mesh {
                message: "no clamped node: the frame is a mechanism".into(),
            });
        }
        for (k, c) in self.nodes.iter().enumerate() {
            if !(c[0].is_finite() && c[1].is_finite()) {
                return Err(BeamError::Mesh {
                    message: format!("node {k} has a non-finite coordinate {c:?}"),
                });
            }
        }
        for (k, e) in self.elements.iter().enumerate() {
            if e.i >= nn || e.j >= nn || e.i == e.j {
                return Err(BeamError::Mesh {
                    message: format!("element {k} joins nodes {} and {} of {nn}", e.i, e.j),
                });
            }
            if !(e.ea.is_finite() && e.ea > 0.0 && e.ei.is_finite() && e.ei > 0.0) {
                return Err(BeamError::Mesh {
                    message: format!(
                        "element {k}: EA = {}, EI = {} must be finite and > 0",
                        e.ea, e.ei
                    ),
                });
            }
            let (dx, dy) = (
                self.nodes[e.j][0] - self.nodes[e.i][0],
                self.nodes[e.j][1] - self.nodes[e.i][1],
            );
            if dx.hypot(dy) <= 0.0 {
                return Err(BeamError::Mesh {
                    message: format!("element {k} has zero length"),
                });
            }
        }
        Ok(())
    }

    /// Solve the frame for every load case with one factorisation.
    pub fn solve(&self, cases: &[LoadCase]) -> Result<Vec<Displacements>, BeamError> {
        self.check()?;
        let nn = self.nodes.len();
        let (map, n) = dof_map(self)?;
        if n == 0 {
            return Err(BeamError::Mesh {
                message: "every degree of freedom is fixed".into(),
            });
        }
        // Element stiffnesses in global axes and their equation numbers.
        let mut elems = Vec::with_capacity(self.elements.len());
        let mut bandwidth = 0;
        for e in &self.elements {
            let (dx, dy) = (
                self.nodes[e.j][0] - self.nodes[e.i][0],
                self.nodes[e.j][1] - self.nodes[e.i][1],
            );
            let len = dx.hypot(dy);
            let k = element_stiffness(len, dx / len, dy / len, e.ea, e.ei);
            let dofs = [
                3 * e.i,
                3 * e.i + 1,
                3 * e.i + 2,
                3 * e.j,
                3 * e.j + 1,
                3 * e.j + 2,
            ];
            let eqs = dofs
                .iter()
                .flat_map(|&d| map[d].as_slice().iter().map(|t| t.0));
            let (lo, hi) = eqs.fold((usize::MAX, 0), |(a, b), q| (a.min(q), b.max(q)));
            if lo <= hi {
                bandwidth = bandwidth.max(hi - lo);
            }
            elems.push((k, dofs));
        }
        // Visit every upper-triangle contribution (row <= col) of K.
        let each = |f: &mut dyn FnMut(usize, usize, f64)| {
            for (k, dofs) in &elems {
                for (r, &gr) in dofs.iter().enumerate() {
                    for &(er, cr) in map[gr].as_slice() {
                        for (c, &gc) in dofs.iter().enumerate() {
                            for &(ec, cc) in map[gc].as_slice() {
                                if er <= ec {
                                    f(er, ec, cr * cc * k[r][c]);
                                }
                            }
                        }
                    }
                }
            }
        };
        // A chain numbered along its length is banded: assemble in band storage (no sort)
        // and factorise in its own order (no fill outside the band); any other frame goes
        // through triplets and AMD.
        let banded = bandwidth <= 32;
        let (col_ptr, row_idx, mut val) = if banded {
            let w = bandwidth + 1;
            let mut band = vec![0.0; n * w];
            each(&mut |r, c, v| band[c * w + (c - r)] += v);
            let mut col_ptr = Vec::with_capacity(n + 1);
            let mut row_idx = Vec::with_capacity(n * w);
            let mut val = Vec::with_capacity(n * w);
            col_ptr.push(0);
            for c in 0..n {
                for r in c.saturating_sub(bandwidth)..=c {
                    let v = band[c * w + (c - r)];
                    if v != 0.0 || r == c {
                        row_idx.push(r);
                        val.push(v);
                    }
                }
                col_ptr.push(row_idx.len());
            }
            (col_ptr, row_idx, val)
        } else {
            let mut triplets: Vec<Triplet<usize, usize, f64>> =
                Vec::with_capacity(elems.len() * 21);
            each(&mut |r, c, v| triplets.push(Triplet::new(r, c, v)));
            let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets).map_err(
                |e| BeamError::Mesh {
                    message: format!("assembly failed: {e:?}"),
                },
            )?;
            (
                m.symbolic().col_ptr().to_vec(),
                m.symbolic().row_idx().to_vec(),
                m.val().to_vec(),
            )
        };
        // Symmetric Jacobi scaling K~ = S K S, S = diag(K_ii^-1/2): translations and
        // rotations, soft wire and stiff guide all get unit diagonals before Cholesky.
        let mut diag = vec![0.0; n];
        for c in 0..n {
            for p in col_ptr[c]..col_ptr[c + 1] {
                if row_idx[p] == c {
                    diag[c] += val[p];
                }
            }
        }
        if let Some(k) = diag.iter().position(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(BeamError::NotPositiveDefinite {
                message: format!("equation {k} has no stiffness (diagonal {})", diag[k]),
                equations: n,
            });
        }
        let scale: Vec<f64> = diag.iter().map(|d| 1.0 / d.sqrt()).collect();
        for c in 0..n {
            for p in col_ptr[c]..col_ptr[c + 1] {
                val[p] *= scale[row_idx[p]] * scale[c];
            }
        }
        let symbolic =
            faer::sparse::SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let kmat = SparseColMat::new(symbolic, val);
        let llt = Factor::new(&kmat, banded)?;
        let mut rhs = Mat::<f64>::zeros(n, cases.len());
        for (col, case) in cases.iter().enumerate() {
            for l in &case.nodal {
                if l.node >= nn {
                    return Err(BeamError::Mesh {
                        message: format!("load on node {} of {nn}", l.node),
                    });
                }
                for (d, v) in [l.fx, l.fy, l.moment].into_iter().enumerate() {
                    for &(e, c) in map[3 * l.node + d].as_slice() {
                        rhs[(e, col)] += c * v;
                    }
                }
            }
            for &(el, kappa) in &case.curvature {
                let e = self.elements.get(el).ok_or_else(|| BeamError::Mesh {
                    message: format!("curvature on element {el} of {}", self.elements.len()),
                })?;
                // Equivalent nodal loads of a free curvature: end moments -EI k, +EI k
                // (rotations are the same in local and global axes).
                let m = e.ei * kappa;
                for &(r, c) in map[3 * e.i + 2].as_slice() {
                    rhs[(r, col)] -= c * m;
                }
                for &(r, c) in map[3 * e.j + 2].as_slice() {
                    rhs[(r, col)] += c * m;
                }
            }
        }
        for col in 0..cases.len() {
            for (r, sc) in scale.iter().enumerate() {
                rhs[(r, col)] *= sc;
            }
        }
        // Cholesky is backward stable: the residual is at round-off whatever K's condition
        // number; the forward error grows with it (a stiff guide on short elements).
        llt.solve(rhs.as_mut());
        for col in 0..cases.len() {
            for (r, sc) in scale.iter().enumerate() {
                rhs[(r, col)] *= sc;
            }
        }
        let mut out = Vec::with_capacity(cases.len());
        for col in 0..cases.len() {
            let mut nodes = vec![[0.0; 3]; nn];
            for (node, d) in nodes.iter_mut().enumerate() {
                for (k, slot) in d.iter_mut().enumerate() {
                    *slot = map[3 * node + k]
                        .as_slice()
                        .iter()
                        .map(|&(e, c)| c * rhs[(e, col)])
                        .sum();
                }
            }
            if nodes.iter().flatten().any(|v| !v.is_finite()) {
                return Err(BeamError::NotPositiveDefinite {
                    message: "solution is not finite".into(),
                    equations: n,
                });
            }
            out.push(Displacements { nodes });
        }
        Ok(out)
    }
}
