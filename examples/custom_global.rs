//! A global controller of one's own: the algebraic saturation v(x) = −k·x / √(1 + (k·x/b)²),
//! bounded by b with slope −k at 0, checked for the sector condition and its slope, then used as
//! v_g1 and v_g2 of a uniting controller. This is the code of `docs/guide.md`.
//! Run: `cargo run --release --example custom_global`.

use ava_control::global::{check_sector_condition, check_slope};
use ava_control::{ConstantInertia, Desired, GainSpec, GlobalController, UnitingController};
use nalgebra::DMatrix;
use num_dual::DualNum;

/// v(x) = −k·x / √(1 + (k·x/b)²) with one bound b > 0 and slope k > 0 for every joint.
struct AlgebraicSaturation {
    bound: f64,
    gain: f64,
}

impl GlobalController for AlgebraicSaturation {
    fn value<D: DualNum<Primitive = f64> + Copy>(&self, _joint: usize, x: D) -> D {
        let r = x * (self.gain / self.bound);
        x * (-self.gain) / (r * r + 1.0).sqrt()
    }

    fn slope(&self, _joint: usize, x: f64) -> f64 {
        let r = x * self.gain / self.bound;
        -self.gain / (1.0 + r * r).powf(1.5)
    }

    fn dof(&self) -> Option<usize> {
        None // the same function at every joint
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let g = AlgebraicSaturation {
        bound: 2.0,
        gain: 5.0,
    };
    // The hypotheses Theorem 2 puts on a global controller: x·v(x) ≤ 0, and a slope that is the
    // derivative of the value (the closed form of the reference acceleration uses it).
    let points: Vec<f64> = (-400..=400).map(|i| f64::from(i) * 0.05).collect();
    check_sector_condition(&g, 0, points.iter().copied())?;
    for &x in &points {
        check_slope(&g, 0, x, 1e-12)?;
    }
    println!("sector condition and slope hold at {} points", points.len());

    let n = 3;
    let gains = GainSpec {
        k1: 10.0.into(),
        k2: 20.0.into(),
        k3: 5.0.into(),
        h1: 30.0.into(),
        h2: 10.0.into(),
        h3: 2.0.into(),
        sigma_bar: 0.1.into(),
        rho_bar: 0.5.into(),
    }
    .validate(n)?;
    let model = ConstantInertia::new(DMatrix::identity(n, n), vec![0.0; n])?;
    let g1 = AlgebraicSaturation {
        bound: 1.0,
        gain: 2.0,
    };
    let mut controller = UnitingController::new(model, &gains, g1, g)?;
    let out = controller.step(
        &[0.5, -1.0, 2.0],
        &[0.0; 3],
        Desired::new(&[0.0; 3], &[0.0; 3], &[0.0; 3]),
        1e-3,
    )?;
    println!("v_g1 = {:?}", out.v_g1);
    println!("u    = {:?}", out.torque);
    Ok(())
}
