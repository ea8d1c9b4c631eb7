//! Voxel sets on a regular lattice: membership, volume, union and
//! intersection, exact Euclidean distance transform, PLY export.

use std::io::Write;

use nalgebra::Vector3;

/// A regular lattice: voxel `(i, j, k)` has centre `origin + res (i, j, k)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    /// Centre of voxel (0, 0, 0).
    pub origin: Vector3<f64>,
    /// Edge length (m).
    pub res: f64,
    /// Voxels along x, y, z.
    pub dims: [usize; 3],
}

impl Lattice {
    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }
    /// Whether the lattice is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Linear index of a voxel.
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }
    /// The voxel whose cell contains `p`, if inside the lattice.
    pub fn cell(&self, p: &Vector3<f64>) -> Option<[usize; 3]> {
        let mut out = [0usize; 3];
        for a in 0..3 {
            let t = (p[a] - self.origin[a]) / self.res + 0.5;
            // For t >= 0 the cast is the floor (and cheaper than calling it).
            if !(t >= 0.0 && t < self.dims[a] as f64) {
                return None;
            }
            out[a] = t as usize;
        }
        Some(out)
    }
    /// Centre of a voxel.
    pub fn center(&self, i: usize, j: usize, k: usize) -> Vector3<f64> {
        self.origin + Vector3::new(i as f64, j as f64, k as f64) * self.res
    }
}

/// A set of voxels of a lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelSet {
    /// The lattice.
    pub lattice: Lattice,
    bits: Vec<u64>,
}

impl VoxelSet {
    /// The empty set.
    pub fn empty(lattice: Lattice) -> Self {
        VoxelSet {
            lattice,
            bits: vec![0; lattice.len().div_ceil(64)],
        }
    }
    /// Adds voxel `idx` (linear index; ignored outside the lattice).
    pub fn insert(&mut self, idx: usize) {
        if idx < self.lattice.len() {
            self.bits[idx / 64] |= 1 << (idx % 64);
        }
    }
    /// Whether voxel `idx` is in the set (false outside the lattice).
    pub fn get(&self, idx: usize) -> bool {
        idx < self.lattice.len() && self.bits[idx / 64] >> (idx % 64) & 1 == 1
    }
    /// Whether the voxel containing `p` is in the set (false outside the lattice).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        match self.lattice.cell(p) {
            Some([i, j, k]) => self.get(self.lattice.index(i, j, k)),
            None => false,
        }
    }
    /// Number of voxels.
    pub fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }
    /// Volume (m^3): count times `res^3`.
    pub fn volume(&self) -> f64 {
        self.count() as f64 * self.lattice.res.powi(3)
    }
    /// In-place union with a set on the same lattice.
    pub fn union_with(&mut self, other: &VoxelSet) {
        for (a, b) in self.bits.iter_mut().zip(&other.bits) {
            *a |= *b;
        }
    }
    /// Intersection with a set on the same lattice.
    pub fn intersection(&self, other: &VoxelSet) -> VoxelSet {
        VoxelSet {
            lattice: self.lattice,
            bits: self
                .bits
                .iter()
                .zip(&other.bits)
                .map(|(a, b)| a & b)
                .collect(),
        }
    }
    /// Whether no voxel is in the set.
    pub fn is_empty(&self) -> bool {
        self.bits.iter().all(|w| *w == 0)
    }
    /// Centres of the voxels in the set.
    pub fn centers(&self) -> Vec<Vector3<f64>> {
        let l = self.lattice;
        let mut out = Vec::new();
        for k in 0..l.dims[2] {
            for j in 0..l.dims[1] {
                for i in 0..l.dims[0] {
                    if self.get(l.index(i, j, k)) {
                        out.push(l.center(i, j, k));
                    }
                }
            }
        }
        out
    }
}

/// Squared Euclidean distance transform (Felzenszwalb-Huttenlocher) of a
/// boolean grid, in voxel units: `out[v]` is the squared distance from
/// voxel `v`'s centre to the nearest marked voxel centre (`f64::INFINITY` if none);
/// empty if `marked` does not hold `dims` voxels.
pub fn squared_edt(marked: &[bool], dims: [usize; 3]) -> Vec<f64> {
    if marked.len() != dims[0] * dims[1] * dims[2] {
        return Vec::new();
    }
    let mut f: Vec<f64> = marked
        .iter()
        .map(|&m| if m { 0.0 } else { f64::INFINITY })
        .collect();
    let n = dims[0].max(dims[1]).max(dims[2]);
    let mut line = vec![0.0; n];
    let mut outl = vec![0.0; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    let strides = [1, dims[0], dims[0] * dims[1]];
    for axis in 0..3 {
        let len = dims[axis];
        let (o1, o2) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        for b in 0..dims[o2] {
            for a in 0..dims[o1] {
                let base = a * strides[o1] + b * strides[o2];
                for t in 0..len {
                    line[t] = f[base + t * strides[axis]];
                }
                edt_1d(&line[..len], &mut outl[..len], &mut v, &mut z);
                for t in 0..len {
                    f[base + t * strides[axis]] = outl[t];
                }
            }
        }
    }
    f
}

fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    // Skip the infinite samples: the lower envelope of the finite parabolas.
    let mut k: isize = -1;
    for q in 0..n {
        if !f[q].is_finite() {
            continue;
        }
        let fq = f[q] + (q * q) as f64;
        loop {
            if k < 0 {
                k = 0;
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            let p = v[k as usize];
            let s = (fq - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k as usize] {
                k -= 1;
                continue;
            }
            k += 1;
            v[k as usize] = q;
            z[k as usize] = s;
            z[k as usize + 1] = f64::INFINITY;
            break;
        }
    }
    if k < 0 {
        d.iter_mut().for_each(|x| *x = f64::INFINITY);
        return;
    }
    let mut j = 0usize;
    for (q, dq) in d.iter_mut().enumerate() {
        while z[j + 1] < q as f64 {
            j += 1;
        }
        let p = v[j];
        let dx = q as f64 - p as f64;
        *dq = dx * dx + f[p];
    }
}

/// Writes labelled points as an ASCII PLY point cloud (metres) with a
/// per-vertex `uchar label`.
pub fn write_ply<W: Write>(out: &mut W, points: &[(Vector3<f64>, u8)]) -> std::io::Result<()> {
    writeln!(out, "ply")?;
    writeln!(out, "format ascii 1.0")?;
    writeln!(out, "comment feelgrasp hand workspace, palm frame, metres")?;
    writeln!(out, "element vertex {}", points.len())?;
    writeln!(out, "property double x")?;
    writeln!(out, "property double y")?;
    writeln!(out, "property double z")?;
    writeln!(out, "property uchar label")?;
    writeln!(out, "end_header")?;
    for (p, l) in points {
        writeln!(out, "{} {} {} {}", p.x, p.y, p.z, l)?;
    }
    Ok(())
}
