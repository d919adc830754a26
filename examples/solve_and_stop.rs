//! Solve a shipped scene through the library and stop at the first unstable
//! state: `cargo run --release --example solve_and_stop`.

use std::ops::ControlFlow;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = rodnet::parse(&std::fs::read("scenes/fig6-9-case3-compression.json")?)?;
    let pb = rodnet::problem(&scene)?;
    let results = rodnet::solve_problem(&scene, pb, None, Default::default(), |step| {
        println!("lambda {:.2}  force_hat {:?}", step.lambda, step.force_hat);
        if step.negative_eigenvalues > 0 {
            ControlFlow::Break(()) // stop at the first unstable state
        } else {
            ControlFlow::Continue(())
        }
    })?;
    println!("{} steps, status {}", results.steps.len(), results.status);
    Ok(())
}
