//! Exact first and second derivatives of small stencil functions by
//! forward-mode differentiation.
//!
//! Every energy term of rodnet is written once, generically over [`Scalar`],
//! and evaluated three ways: with `f64` (value), [`Dual1<N>`] (value and
//! gradient) and [`Dual2<N>`] (value, gradient and Hessian). The derivatives
//! are the exact analytic derivatives of the written formula (chain rule applied
//! operation by operation, no step size), so they agree with the value to
//! round-off; unit tests still compare them with finite differences.
//! The stencils' production derivatives use these duals in small numbers of
//! variables only (the energy in the four invariants of `energy::jet`, and the
//! fallback frame jet); forward mode on all eight stencil variables is the
//! reference the tests compare the structured derivatives with.
//!
//! For a unary function f: v = f(a), g = f'(a) ga, H = f'(a) Ha + f''(a) ga ga^T.
//! For a product: H(ab) = a Hb + b Ha + ga gb^T + gb ga^T.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic a stencil energy needs.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant: value v, zero gradient and Hessian.
    fn cst(v: f64) -> Self;
    /// The value, without derivatives (e.g. to choose a branch of the density).
    fn val(&self) -> f64;
    /// Square root, with derivative 1/(2 sqrt a) (undefined at a = 0).
    fn sqrt(self) -> Self;
    /// Sine, with derivatives cos a and -sin a.
    fn sin(self) -> Self;
    /// Cosine, with derivatives -sin a and -cos a.
    fn cos(self) -> Self;
    /// atan2(self, x)
    fn atan2(self, x: Self) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline]
    fn val(&self) -> f64 {
        *self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// Value and gradient with respect to N variables.
#[derive(Clone, Copy, Debug)]
pub struct Dual1<const N: usize> {
    /// The value f.
    pub v: f64,
    /// The gradient, g[i] = df/dv_i.
    pub g: [f64; N],
}

/// Value, gradient and (symmetric, full) Hessian with respect to N variables.
#[derive(Clone, Copy, Debug)]
pub struct Dual2<const N: usize> {
    /// The value f.
    pub v: f64,
    /// The gradient, g[i] = df/dv_i.
    pub g: [f64; N],
    /// The Hessian, h[i][j] = d2f/dv_i dv_j, stored in full (both triangles).
    pub h: [[f64; N]; N],
}

impl<const N: usize> Dual1<N> {
    /// The i-th independent variable with value v.
    pub fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Self { v, g }
    }
    #[inline]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut g = self.g;
        for x in g.iter_mut() {
            *x *= df;
        }
        Self { v: f, g }
    }
}

impl<const N: usize> Dual1<N> {
    /// A value depending on M variables, as one depending on N: variable i becomes offset + i.
    pub fn lift<const M: usize>(x: Dual1<M>, offset: usize) -> Self {
        let mut g = [0.0; N];
        g[offset..offset + M].copy_from_slice(&x.g);
        Self { v: x.v, g }
    }
}

impl<const N: usize> Dual2<N> {
    /// A value depending on M variables, as one depending on N: variable i becomes offset + i.
    pub fn lift<const M: usize>(x: Dual2<M>, offset: usize) -> Self {
        let mut out = Self {
            v: x.v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        };
        out.g[offset..offset + M].copy_from_slice(&x.g);
        for i in 0..M {
            out.h[offset + i][offset..offset + M].copy_from_slice(&x.h[i]);
        }
        out
    }
}

impl<const N: usize> Dual2<N> {
    /// The value and gradient alone.
    #[inline]
    pub fn first(&self) -> Dual1<N> {
        Dual1 {
            v: self.v,
            g: self.g,
        }
    }

    /// The i-th independent variable with value v.
    pub fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Self {
            v,
            g,
            h: [[0.0; N]; N],
        }
    }
    #[inline]
    fn chain(mut self, f: f64, df: f64, d2f: f64) -> Self {
        // in place, upper triangle mirrored (row i reads g[j], j >= i, not yet scaled)
        for i in 0..N {
            let gi = d2f * self.g[i];
            for j in i..N {
                let x = df * self.h[i][j] + gi * self.g[j];
                self.h[i][j] = x;
                self.h[j][i] = x;
            }
            self.g[i] *= df;
        }
        self.v = f;
        self
    }
}

macro_rules! dual_common {
    ($T:ident) => {
        impl<const N: usize> Add<f64> for $T<N> {
            type Output = Self;
            #[inline]
            fn add(mut self, b: f64) -> Self {
                self.v += b;
                self
            }
        }
        impl<const N: usize> Sub<f64> for $T<N> {
            type Output = Self;
            #[inline]
            fn sub(mut self, b: f64) -> Self {
                self.v -= b;
                self
            }
        }
        impl<const N: usize> Div<f64> for $T<N> {
            type Output = Self;
            #[inline]
            fn div(self, b: f64) -> Self {
                // the value exactly as f64 division, so all three evaluations agree bit for bit
                let mut q = self * (1.0 / b);
                q.v = self.v / b;
                q
            }
        }
        impl<const N: usize> Sub for $T<N> {
            type Output = Self;
            #[inline]
            fn sub(self, b: Self) -> Self {
                self + (-b)
            }
        }
        impl<const N: usize> Div for $T<N> {
            type Output = Self;
            #[inline]
            fn div(self, b: Self) -> Self {
                let v = self.v / b.v;
                let mut q = self * b.recip();
                q.v = v;
                q
            }
        }
    };
}

dual_common!(Dual1);
dual_common!(Dual2);

impl<const N: usize> Dual1<N> {
    #[inline]
    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r)
    }
}
impl<const N: usize> Dual2<N> {
    #[inline]
    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }
}

impl<const N: usize> Add for Dual1<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, b: Self) -> Self {
        self.v += b.v;
        for i in 0..N {
            self.g[i] += b.g[i];
        }
        self
    }
}
impl<const N: usize> Neg for Dual1<N> {
    type Output = Self;
    #[inline]
    fn neg(mut self) -> Self {
        self.v = -self.v;
        for x in self.g.iter_mut() {
            *x = -*x;
        }
        self
    }
}
impl<const N: usize> Mul<f64> for Dual1<N> {
    type Output = Self;
    #[inline]
    fn mul(mut self, b: f64) -> Self {
        self.v *= b;
        for x in self.g.iter_mut() {
            *x *= b;
        }
        self
    }
}
impl<const N: usize> Mul for Dual1<N> {
    type Output = Self;
    #[inline]
    fn mul(self, b: Self) -> Self {
        let mut g = [0.0; N];
        for i in 0..N {
            g[i] = self.v * b.g[i] + b.v * self.g[i];
        }
        Self { v: self.v * b.v, g }
    }
}

impl<const N: usize> Add for Dual2<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, b: Self) -> Self {
        self.v += b.v;
        for i in 0..N {
            self.g[i] += b.g[i];
            for j in 0..N {
                self.h[i][j] += b.h[i][j];
            }
        }
        self
    }
}
impl<const N: usize> Neg for Dual2<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self * -1.0
    }
}
impl<const N: usize> Mul<f64> for Dual2<N> {
    type Output = Self;
    #[inline]
    fn mul(mut self, b: f64) -> Self {
        self.v *= b;
        for i in 0..N {
            self.g[i] *= b;
            for j in 0..N {
                self.h[i][j] *= b;
            }
        }
        self
    }
}
impl<const N: usize> Mul for Dual2<N> {
    type Output = Self;
    #[inline]
    fn mul(self, mut b: Self) -> Self {
        // in place in b (no zeroed temporary); the Hessian is symmetric, so the
        // upper triangle is computed and mirrored
        let (bv, bg) = (b.v, b.g);
        for i in 0..N {
            for j in i..N {
                let x =
                    self.v * b.h[i][j] + bv * self.h[i][j] + self.g[i] * bg[j] + bg[i] * self.g[j];
                b.h[i][j] = x;
                b.h[j][i] = x;
            }
            b.g[i] = self.v * bg[i] + bv * self.g[i];
        }
        b.v = self.v * bv;
        b
    }
}

impl<const N: usize> Scalar for Dual1<N> {
    #[inline]
    fn cst(v: f64) -> Self {
        Self { v, g: [0.0; N] }
    }
    #[inline]
    fn val(&self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s)
    }
    #[inline]
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos())
    }
    #[inline]
    fn cos(self) -> Self {
        self.chain(self.v.cos(), -self.v.sin())
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        // d atan2(y,x) = (x dy - y dx)/(x^2+y^2)
        let r2 = self.v * self.v + x.v * x.v;
        let mut g = [0.0; N];
        for i in 0..N {
            g[i] = (x.v * self.g[i] - self.v * x.g[i]) / r2;
        }
        Self {
            v: self.v.atan2(x.v),
            g,
        }
    }
}

impl<const N: usize> Scalar for Dual2<N> {
    #[inline]
    fn cst(v: f64) -> Self {
        Self {
            v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
    #[inline]
    fn val(&self) -> f64 {
        self.v
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * s * s))
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        // phi = atan2(y, x): with r2 = x^2 + y^2,
        // d phi = (x dy - y dx)/r2,
        // d2 phi = [x d2y - y d2x + dx dy^T - dy dx^T]/r2 (antisymmetric part cancels after
        //          symmetrization) - (x dy - y dx)(2x dx + 2y dy)^T / r2^2, symmetrized.
        let (y, xv) = (self.v, x.v);
        let r2 = y * y + xv * xv;
        let mut out = Self::cst(y.atan2(xv));
        let mut gp = [0.0; N];
        let mut gr = [0.0; N];
        for i in 0..N {
            gp[i] = (xv * self.g[i] - y * x.g[i]) / r2;
            gr[i] = 2.0 * (xv * x.g[i] + y * self.g[i]);
        }
        out.g = gp;
        for i in 0..N {
            for j in 0..N {
                let num =
                    xv * self.h[i][j] - y * x.h[i][j] + x.g[j] * self.g[i] - self.g[j] * x.g[i];
                let a = num / r2 - gp[i] * gr[j] / r2;
                let b_ = {
                    let numt =
                        xv * self.h[j][i] - y * x.h[j][i] + x.g[i] * self.g[j] - self.g[i] * x.g[j];
                    numt / r2 - gp[j] * gr[i] / r2
                };
                out.h[i][j] = 0.5 * (a + b_);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<T: Scalar>(x: T, y: T) -> T {
        (x * y + x.sin()).atan2(y.cos() + 2.0) + (x * x + y * y + 1.0).sqrt() / (y + 3.0)
    }

    #[test]
    fn dual2_matches_finite_differences() {
        let (x0, y0) = (0.7, -0.3);
        let d = f(Dual2::<2>::var(x0, 0), Dual2::<2>::var(y0, 1));
        assert!((d.v - f(x0, y0)).abs() < 1e-15);
        let h = 1e-5;
        let gx = (f(x0 + h, y0) - f(x0 - h, y0)) / (2.0 * h);
        let gy = (f(x0, y0 + h) - f(x0, y0 - h)) / (2.0 * h);
        assert!((d.g[0] - gx).abs() < 1e-8 && (d.g[1] - gy).abs() < 1e-8);
        let g1 = |x: f64, y: f64| f(Dual1::<2>::var(x, 0), Dual1::<2>::var(y, 1)).g;
        let hxx = (g1(x0 + h, y0)[0] - g1(x0 - h, y0)[0]) / (2.0 * h);
        let hxy = (g1(x0, y0 + h)[0] - g1(x0, y0 - h)[0]) / (2.0 * h);
        let hyy = (g1(x0, y0 + h)[1] - g1(x0, y0 - h)[1]) / (2.0 * h);
        assert!((d.h[0][0] - hxx).abs() < 1e-7, "{} {}", d.h[0][0], hxx);
        assert!((d.h[0][1] - hxy).abs() < 1e-7 && (d.h[1][0] - hxy).abs() < 1e-7);
        assert!((d.h[1][1] - hyy).abs() < 1e-7);
    }
}
