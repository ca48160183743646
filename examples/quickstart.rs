//! Five-minute tour: validated gains, global controllers, a uniting controller on a
//! constant-inertia plant, and a control loop closed by a crude explicit-Euler plant.
//! Run: `cargo run --release --example quickstart`.

use ava_control::global::{GlobalRole, GlobalSpec};
use ava_control::{ConstantInertia, Desired, GainSpec, UnitingController};
use nalgebra::{DMatrix, DVector};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n = 2;

    // Gains of Theorem 2: a number applies to every joint, a list gives one value per joint.
    let spec = GainSpec {
        k1: 10.0.into(),            // K1, local gain (1/s)
        k2: 20.0.into(),            // K2 > K3, sigma contraction rate (1/s)
        k3: 5.0.into(),             // K3 > 0, sigma expansion rate (1/s)
        h1: 30.0.into(),            // H1, damping gain (N m s/rad)
        h2: 10.0.into(),            // H2 > H3, rho contraction rate (1/s)
        h3: 2.0.into(),             // H3 > 0, rho expansion rate (1/s)
        sigma_bar: 0.1.into(),      // base width of the sigma window (rad)
        rho_bar: [0.5, 1.0].into(), // base width of the rho window (rad/s), per joint
    };
    // Checks every hypothesis; an error names the parameter, the joint and the inequality.
    let gains = spec.validate(n)?;

    // Global controllers: v_g1 (a velocity) downstream, v_g2 (a torque) upstream.
    let g1 = GlobalSpec::Tanh {
        bound: 1.0.into(),
        gain: 2.0.into(),
    }
    .build(GlobalRole::Downstream, n)?;
    let g2 = GlobalSpec::Tanh {
        bound: 20.0.into(),
        gain: 5.0.into(),
    }
    .build(GlobalRole::Upstream, n)?;

    // The plant: constant inertia M (SPD), C = 0, constant gravity torque g.
    let mass = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
    let gravity = vec![0.0, -4.9];
    let model = ConstantInertia::new(mass.clone(), gravity.clone())?;
    let mut controller = UnitingController::new(model, &gains, g1, g2)?;
    // sigma(0), rho(0); the default is sigma_bar, rho_bar. Zero would never open a window.
    controller.set_state(&[0.1, 0.1], &[0.5, 1.0])?;

    // Regulate from rest at q = 0 to q_d = (1, -0.5) rad: ten times sigma_bar away.
    let (q_d, v_d, a_d) = ([1.0, -0.5], [0.0; 2], [0.0; 2]);
    let (mut q, mut v) = ([0.0; 2], [0.0; 2]);
    let mut u = [0.0; 2];
    let m_inv = mass.try_inverse().ok_or("M is invertible")?;
    let dt = 1e-3;
    println!("    t      q1       q2       u1       u2    sigma1   E_sigma1");
    for k in 0..=2000 {
        let out = controller.step(&q, &v, Desired::new(&q_d, &v_d, &a_d), dt)?;
        u.copy_from_slice(&out.torque);
        if k % 250 == 0 {
            let t = f64::from(k) * dt;
            println!(
                "{t:5.2} {:8.4} {:8.4} {:8.3} {:8.3} {:8.4} {:8.4}",
                q[0],
                q[1],
                u[0],
                u[1],
                controller.sigma()[0],
                controller.output().e_sigma[0]
            );
        }
        // Plant M v' = u - g (C = 0), one explicit Euler step.
        let accel = &m_inv * DVector::from_iterator(2, (0..2).map(|i| u[i] - gravity[i]));
        for i in 0..2 {
            q[i] += dt * v[i];
            v[i] += dt * accel[i];
        }
    }
    println!(
        "final error: {:.2e}, {:.2e} rad",
        q[0] - q_d[0],
        q[1] - q_d[1]
    );
    Ok(())
}
