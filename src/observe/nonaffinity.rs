//! Time-averaged node positions and non-affinity.
//!
//! Positions in the engine are wrapped at neighbour rebuilds, so an average of raw coordinates
//! would mix images. [`PositionAverage`] follows each node's unwrapped displacement from a
//! reference configuration (minimum image between consecutive samples, which must be closer than
//! half a box) and accumulates its first and second moments.
//!
//! Non-affinity follows docs/model.md ("The linear modulus protocol"): Gamma = < (r - r_aff)^2 > / epsilon^2 over nodes, with r_aff the
//! affine image of the time-averaged rest position. A rigid translation of the whole network is
//! not a non-affine motion (the centre of mass diffuses under the thermostat), so the mean
//! displacement over nodes is removed first *(ours)*.

use crate::cell::Cell;

/// Running moments of the unwrapped positions of every node.
#[derive(Clone, Debug)]
pub struct PositionAverage {
    /// Reference positions (length), the first sample.
    pub ref_x: Vec<f64>,
    /// Reference positions (length).
    pub ref_y: Vec<f64>,
    prev_x: Vec<f64>,
    prev_y: Vec<f64>,
    ux: Vec<f64>,
    uy: Vec<f64>,
    sum_x: Vec<f64>,
    sum_y: Vec<f64>,
    sum_sq: Vec<f64>,
    /// Running sums of the node-mean displacement (the centre of mass's, all masses 1): its x,
    /// its y and its squared length.
    com: [f64; 3],
    /// Samples taken.
    pub samples: u64,
}

impl PositionAverage {
    /// Starts an average with `x, y` as the reference (not counted as a sample).
    pub fn new(x: &[f64], y: &[f64]) -> Self {
        let n = x.len();
        PositionAverage {
            ref_x: x.to_vec(),
            ref_y: y.to_vec(),
            prev_x: x.to_vec(),
            prev_y: y.to_vec(),
            ux: vec![0.0; n],
            uy: vec![0.0; n],
            sum_x: vec![0.0; n],
            sum_y: vec![0.0; n],
            sum_sq: vec![0.0; n],
            com: [0.0; 3],
            samples: 0,
        }
    }

    /// Adds one sample of the positions in box `cell`.
    pub fn sample(&mut self, cell: &Cell, x: &[f64], y: &[f64]) {
        let (mut cx, mut cy) = (0.0, 0.0);
        for k in 0..x.len() {
            let (dx, dy) = cell.displacement(x[k], y[k], self.prev_x[k], self.prev_y[k]);
            self.ux[k] += dx;
            self.uy[k] += dy;
            self.prev_x[k] = x[k];
            self.prev_y[k] = y[k];
            self.sum_x[k] += self.ux[k];
            self.sum_y[k] += self.uy[k];
            self.sum_sq[k] += self.ux[k] * self.ux[k] + self.uy[k] * self.uy[k];
            cx += self.ux[k];
            cy += self.uy[k];
        }
        let n = x.len().max(1) as f64;
        let (cx, cy) = (cx / n, cy / n);
        self.com[0] += cx;
        self.com[1] += cy;
        self.com[2] += cx * cx + cy * cy;
        self.samples += 1;
    }

    /// Time-averaged positions (length), unwrapped from the reference.
    pub fn mean(&self) -> (Vec<f64>, Vec<f64>) {
        let s = self.samples.max(1) as f64;
        (
            self.ref_x
                .iter()
                .zip(&self.sum_x)
                .map(|(r, u)| r + u / s)
                .collect(),
            self.ref_y
                .iter()
                .zip(&self.sum_y)
                .map(|(r, u)| r + u / s)
                .collect(),
        )
    }

    /// dr_fluc = sqrt of the node- and time-averaged squared displacement from each node's
    /// average position (length), the centre of mass's own wandering removed: under the
    /// thermostat the whole network diffuses (by about 2 kT t / (N m gamma) per axis in a window
    /// t), which is not a fluctuation about the nodes' equilibrium positions.
    ///
    /// With u_k a node's displacement and U = mean_k u_k the centre of mass's, the node average
    /// of the time variance of u_k - U is the node average of Var(u_k) minus Var(U), so only the
    /// moments of U need keeping.
    pub fn fluctuation(&self) -> f64 {
        let s = self.samples.max(1) as f64;
        let n = self.ref_x.len().max(1) as f64;
        let var: f64 = (0..self.ref_x.len())
            .map(|k| {
                let (mx, my) = (self.sum_x[k] / s, self.sum_y[k] / s);
                self.sum_sq[k] / s - mx * mx - my * my
            })
            .sum();
        let (cx, cy) = (self.com[0] / s, self.com[1] / s);
        let com_var = self.com[2] / s - cx * cx - cy * cy;
        fluctuation_of(var / n, com_var)
    }
}

/// dr_fluc (length) from the node average of the displacement variances and the centre of
/// mass's displacement variance (length^2), as [`PositionAverage::fluctuation`] defines it;
/// rounding cannot make it imaginary.
pub fn fluctuation_of(node_variance: f64, com_variance: f64) -> f64 {
    (node_variance - com_variance).max(0.0).sqrt()
}

/// The affine image, in box `to`, of positions given in box `from` (fractional coordinates kept).
pub fn affine_image(from: &Cell, to: &Cell, x: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    (
        x.iter()
            .map(|&v| to.from_fraction(0, from.to_fraction(0, v)))
            .collect(),
        y.iter()
            .map(|&v| to.from_fraction(1, from.to_fraction(1, v)))
            .collect(),
    )
}

/// Deviations of `x, y` from `ax, ay` (minimum image in `cell`) with their mean (a rigid
/// translation) removed (length).
fn centred_deviations(
    cell: &Cell,
    x: &[f64],
    y: &[f64],
    ax: &[f64],
    ay: &[f64],
) -> Vec<(f64, f64)> {
    let n = x.len().max(1) as f64;
    let d: Vec<(f64, f64)> = (0..x.len())
        .map(|k| cell.displacement(x[k], y[k], ax[k], ay[k]))
        .collect();
    let mx = d.iter().map(|p| p.0).sum::<f64>() / n;
    let my = d.iter().map(|p| p.1).sum::<f64>() / n;
    d.into_iter().map(|(dx, dy)| (dx - mx, dy - my)).collect()
}

/// Mean squared deviation of `x, y` from `ax, ay`, rigid translation removed (length^2).
pub fn mean_squared_deviation(cell: &Cell, x: &[f64], y: &[f64], ax: &[f64], ay: &[f64]) -> f64 {
    let d = centred_deviations(cell, x, y, ax, ay);
    d.iter().map(|(dx, dy)| dx * dx + dy * dy).sum::<f64>() / d.len().max(1) as f64
}

/// Mean distance |r - r_ref|, rigid translation removed (length): the paper's
/// dr = <|r0_bar - r_init|> when `ax, ay` are the lattice sites.
pub fn mean_deviation(cell: &Cell, x: &[f64], y: &[f64], ax: &[f64], ay: &[f64]) -> f64 {
    let d = centred_deviations(cell, x, y, ax, ay);
    d.iter()
        .map(|(dx, dy)| (dx * dx + dy * dy).sqrt())
        .sum::<f64>()
        / d.len().max(1) as f64
}

/// Non-affinity Gamma = < (r - r_aff)^2 > / epsilon^2 of positions `x, y` in box `cell` at strain
/// `strain`, against rest positions `rest_x, rest_y` in box `rest_cell` (dimensionless: length^2
/// per strain^2). `None` at zero strain, where it is undefined.
pub fn gamma(
    rest_cell: &Cell,
    rest_x: &[f64],
    rest_y: &[f64],
    cell: &Cell,
    x: &[f64],
    y: &[f64],
    strain: f64,
) -> Option<f64> {
    if strain == 0.0 {
        return None;
    }
    let (ax, ay) = affine_image(rest_cell, cell, rest_x, rest_y);
    Some(mean_squared_deviation(cell, x, y, &ax, &ay) / (strain * strain))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn affine_motion_has_zero_nonaffinity_and_one_displaced_node_is_counted() {
        let rest = Cell::new(4.0, 4.0);
        let strained = Cell::from_bounds([0.0, -0.2], [4.0, 4.2]);
        let (x, y) = (vec![0.5, 1.5, 2.5, 3.5], vec![0.5, 1.5, 2.5, 3.5]);
        let (ax, ay) = affine_image(&rest, &strained, &x, &y);
        assert!(gamma(&rest, &x, &y, &strained, &ax, &ay, 0.1).unwrap() < 1e-24);
        // Move one of four nodes by 0.04 in x: deviations 0.03, -0.01 x3 after removing the mean.
        let mut bx = ax.clone();
        bx[0] += 0.04;
        let g = gamma(&rest, &x, &y, &strained, &bx, &ay, 0.1).unwrap();
        let expected = (0.03f64.powi(2) + 3.0 * 0.01f64.powi(2)) / 4.0 / 0.01;
        assert!((g - expected).abs() < 1e-12, "{g} vs {expected}");
    }

    #[test]
    fn averages_unwrap_across_the_boundary() {
        let cell = Cell::new(4.0, 4.0);
        let mut avg = PositionAverage::new(&[3.95, 2.0], &[1.0, 1.0]);
        // Node 0 oscillates by +-0.1 around x = 3.95 (wrapped to 0.05 when beyond 4); node 1
        // stays. About their centre of mass each moves by +-0.05.
        for &x in &[0.05, 3.85, 0.05, 3.85] {
            avg.sample(&cell, &[x, 2.0], &[1.0, 1.0]);
        }
        let (mx, _) = avg.mean();
        assert!((mx[0] - 3.95).abs() < 1e-12);
        assert!(
            (avg.fluctuation() - 0.05).abs() < 1e-12,
            "{}",
            avg.fluctuation()
        );
    }

    #[test]
    fn a_wandering_centre_of_mass_is_not_a_fluctuation() {
        // Two nodes that move together along a random walk: their spread about their own
        // averages is the walk's, but nothing moves relative to the centre of mass.
        let cell = Cell::new(10.0, 10.0);
        let (mut x, y) = (vec![2.0, 5.0], vec![1.0, 1.0]);
        let mut avg = PositionAverage::new(&x, &y);
        for step in [0.3, -0.1, 0.4, 0.2, -0.5] {
            x.iter_mut().for_each(|v| *v += step);
            avg.sample(&cell, &x, &y);
        }
        assert!(avg.fluctuation() < 1e-7, "{}", avg.fluctuation());
        // Opposite motions of the two nodes leave the centre of mass still: counted in full.
        let mut avg = PositionAverage::new(&[2.0, 5.0], &[1.0, 1.0]);
        for d in [0.1, -0.1, 0.1, -0.1] {
            avg.sample(&cell, &[2.0 + d, 5.0 - d], &[1.0, 1.0]);
        }
        assert!((avg.fluctuation() - 0.1).abs() < 1e-12);
    }
}
