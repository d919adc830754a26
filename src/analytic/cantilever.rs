//! The large-deflection cantilever: an inextensible rod (length L, bending
//! stiffness B) clamped at s = 0 along e1, with a dead load P (-e2) at its free
//! end. With theta the angle of the tangent to e1, B theta' = P (x(L) - x(s)), so
//!   theta'' = -(P/B) cos theta,   theta(0) = 0,   theta'(L) = 0,
//! and the tip is (x, y)(L) = int_0^L (cos theta, -sin theta) ds (y downwards
//! negative). Solved here by shooting on theta'(0) with fourth-order Runge-Kutta
//! at 20000 steps (error far below 1e-10) and bisection.

/// (x_tip, y_tip)/L for alpha = P L^2/B.
pub fn tip(alpha: f64) -> (f64, f64) {
    let n = 20_000;
    let h = 1.0 / n as f64;
    // state (theta, theta', x, y) in units of L; returns the state at s = 1
    let run = |c: f64| {
        let f = |y: [f64; 4]| [y[1], -alpha * y[0].cos(), y[0].cos(), -y[0].sin()];
        let mut y = [0.0, c, 0.0, 0.0];
        for _ in 0..n {
            let k1 = f(y);
            let k2 = f(std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]));
            let k3 = f(std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]));
            let k4 = f(std::array::from_fn(|i| y[i] + h * k3[i]));
            for i in 0..4 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y
    };
    // theta'(0) = alpha int cos theta lies in (0, alpha]; theta'(1) is increasing in it
    let (mut lo, mut hi) = (0.0, alpha);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if run(mid)[1] > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let y = run(0.5 * (lo + hi));
    (y[2], y[3])
}

#[cfg(test)]
mod tests {
    #[test]
    fn small_loads_follow_the_linear_beam() {
        // tip deflection P L^3/(3B) for small alpha
        let a = 1e-4;
        let (x, y) = super::tip(a);
        assert!((y + a / 3.0).abs() < 1e-3 * a / 3.0, "{y}");
        assert!((x - 1.0).abs() < 1e-6);
        // Bisshopp and Drucker's table at alpha = 1: tip deflection 0.30172 L
        let (x, y) = super::tip(1.0);
        assert!((y + 0.30172).abs() < 1e-5, "{y}");
        assert!((1.0 - x - 0.05643).abs() < 1e-4, "{x}");
    }
}
