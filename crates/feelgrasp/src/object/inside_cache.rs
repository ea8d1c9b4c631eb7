//! A lazily filled grid of inside/outside verdicts over a mesh's bounding
//! box, so that the planner's many "is this point inside the object?"
//! questions (one per link per configuration) mostly cost a lookup.
//!
//! The signed distance is 1-Lipschitz and changes sign only at the surface,
//! so every point of a cell lies on the same side as the cell's centre `c`
//! when `|sd(c)|` exceeds the cell's half diagonal. A cell's verdict is
//! found the first time a point falls in it (one signed-distance query at
//! its centre) and kept; points in cells the surface may cross, and points
//! outside the grid, are answered exactly. The cache changes no answer for
//! a closed, consistently wound mesh; for a broken one (holes, flipped
//! faces), whose pseudo-normal sign can flip away from the surface, a
//! point takes its cell centre's sign, the same whatever the order of the
//! questions.

use std::sync::atomic::{AtomicU8, Ordering};

use nalgebra::Vector3;

/// Cells along the box's longest side.
const CELLS_ALONG_LONGEST: f64 = 24.0;

/// Most cells in the grid.
const MAX_CELLS: usize = 64 * 64 * 64;

const UNKNOWN: u8 = 0;
const OUTSIDE: u8 = 1;
const INSIDE: u8 = 2;
const SURFACE: u8 = 3;

/// What [`InsideCache::lookup`] knows about a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Known {
    /// Inside the object, for certain.
    Inside,
    /// Outside the object, for certain.
    Outside,
    /// Not known: ask the mesh.
    Ask,
}

/// The grid: its corner, cell size, counts and one verdict per cell.
pub struct InsideCache {
    origin: Vector3<f64>,
    cell: f64,
    dims: [usize; 3],
    half_diagonal: f64,
    cells: Vec<AtomicU8>,
}

impl InsideCache {
    /// An empty grid over the box `lo..hi` (the mesh's bounding box); no
    /// cells for an empty or non-finite box.
    pub fn new(lo: Vector3<f64>, hi: Vector3<f64>) -> InsideCache {
        let size = hi - lo;
        let longest = size.max();
        let finite = lo.iter().chain(hi.iter()).all(|v| v.is_finite());
        if !finite || longest <= 0.0 {
            return InsideCache {
                origin: lo,
                cell: 1.0,
                dims: [0; 3],
                half_diagonal: 0.0,
                cells: Vec::new(),
            };
        }
        let mut cell = longest / CELLS_ALONG_LONGEST;
        let count = |cell: f64| -> [usize; 3] {
            std::array::from_fn(|k| ((size[k] / cell).ceil() as usize).max(1))
        };
        let mut dims = count(cell);
        while dims.iter().product::<usize>() > MAX_CELLS {
            cell *= 1.25;
            dims = count(cell);
        }
        InsideCache {
            origin: lo,
            cell,
            dims,
            half_diagonal: 0.5 * cell * 3f64.sqrt(),
            cells: (0..dims.iter().product())
                .map(|_| AtomicU8::new(UNKNOWN))
                .collect(),
        }
    }

    /// The cell holding `p` and its centre, if `p` is in the grid.
    fn cell_of(&self, p: &Vector3<f64>) -> Option<(usize, Vector3<f64>)> {
        if self.cells.is_empty() {
            return None;
        }
        let mut ijk = [0usize; 3];
        for k in 0..3 {
            let t = (p[k] - self.origin[k]) / self.cell;
            if !(t >= 0.0 && t < self.dims[k] as f64) {
                return None;
            }
            ijk[k] = t as usize;
        }
        let index = ijk[0] + self.dims[0] * (ijk[1] + self.dims[1] * ijk[2]);
        let centre = self.origin + Vector3::from(ijk.map(|i| (i as f64 + 0.5) * self.cell));
        Some((index, centre))
    }

    /// What the grid knows about `p`, filling its cell's verdict with
    /// `signed_distance` (at the cell's centre) the first time.
    pub fn lookup(
        &self,
        p: &Vector3<f64>,
        signed_distance: impl Fn(&Vector3<f64>) -> f64,
    ) -> Known {
        let Some((index, centre)) = self.cell_of(p) else {
            return Known::Ask;
        };
        let mut state = self.cells[index].load(Ordering::Relaxed);
        if state == UNKNOWN {
            let sd = signed_distance(&centre);
            // A little slack for the distance's rounding.
            let sure = self.half_diagonal * (1.0 + 1e-9) + 1e-12;
            state = if sd > sure {
                OUTSIDE
            } else if sd < -sure {
                INSIDE
            } else {
                SURFACE
            };
            self.cells[index].store(state, Ordering::Relaxed);
        }
        match state {
            OUTSIDE => Known::Outside,
            INSIDE => Known::Inside,
            _ => Known::Ask,
        }
    }
}
