//! Digital Butterworth low-pass design, following `scipy.signal.butter` step by step
//! (`buttap` → `lp2lp_zpk` → `bilinear_zpk` → `zpk2sos(pairing='nearest')` / `zpk2tf`).
//!
//! Design (Oppenheim & Schafer, *Discrete-Time Signal Processing*, 3rd ed., §7.2): the analog
//! prototype of order N has poles `p_m = -exp(iπm/(2N))`, `m = -N+1, -N+3, …, N-1`, and no zeros.
//! With the normalised cut-off `Wn = 2 fc / fs` the pre-warped analog cut-off is
//! `ωa = 4 tan(π Wn / 2)` (bilinear transform with "fs = 2"), poles scale to `ωa p_m`, the gain to
//! `ωa^N`, and the bilinear map `z = (4 + s)/(4 - s)` gives the digital poles; all N digital zeros
//! are at `z = -1`, and the gain becomes `ωa^N · Re(1 / Π(4 - ωa p_m))`, so that |H(1)| = 1.

use crate::error::SignalError;

/// Largest supported filter order.
pub const MAX_ORDER: usize = 64;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct C64 {
    pub re: f64,
    pub im: f64,
}

impl C64 {
    pub fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    pub fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    pub fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    pub fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    pub fn div(self, o: Self) -> Self {
        // Smith's algorithm, robust against overflow.
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let d = o.re + o.im * r;
            Self::new((self.re + self.im * r) / d, (self.im - self.re * r) / d)
        } else {
            let r = o.re / o.im;
            let d = o.re * r + o.im;
            Self::new((self.re * r + self.im) / d, (self.im * r - self.re) / d)
        }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    pub fn scale(self, s: f64) -> Self {
        Self::new(self.re * s, self.im * s)
    }
}

/// Zeros, poles and gain of a digital filter `H(z) = k Π(z - z_i) / Π(z - p_i)`.
#[derive(Clone, Debug, PartialEq)]
pub struct DigitalZpk {
    /// Zeros as (re, im) pairs.
    pub zeros: Vec<(f64, f64)>,
    /// Poles as (re, im) pairs (complex poles appear with their conjugates).
    pub poles: Vec<(f64, f64)>,
    /// Gain k.
    pub gain: f64,
}

pub(crate) fn validate_design(
    order: usize,
    cutoff_hz: f64,
    fs_hz: f64,
) -> Result<f64, SignalError> {
    if order == 0 || order > MAX_ORDER {
        return Err(SignalError::InvalidOrder {
            order,
            max: MAX_ORDER,
        });
    }
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(SignalError::InvalidSamplingRate { fs_hz });
    }
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
        return Err(SignalError::InvalidCutoff { cutoff_hz });
    }
    let nyquist_hz = fs_hz / 2.0;
    let wn = 2.0 * cutoff_hz / fs_hz;
    if cutoff_hz >= nyquist_hz || !(wn < 1.0) || !(wn > 0.0) {
        return Err(SignalError::CutoffNotBelowNyquist {
            cutoff_hz,
            nyquist_hz,
        });
    }
    Ok(wn)
}

/// Digital poles (in `buttap` order) and gain.
fn digital_poles(order: usize, wn: f64) -> (Vec<C64>, f64) {
    let n = order as f64;
    let warped = 2.0 * 2.0 * (std::f64::consts::PI * wn / 2.0).tan();
    let fs2 = C64::new(4.0, 0.0);
    let mut poles = Vec::with_capacity(order);
    let mut prod = C64::new(1.0, 0.0);
    let mut m = -(order as i64) + 1;
    while m < order as i64 {
        let theta = std::f64::consts::PI * m as f64 / (2.0 * n);
        // -exp(iθ), scaled by the warped cut-off (lp2lp_zpk).
        let (s, c) = theta.sin_cos();
        let p_analog = C64::new(-c, -s).scale(warped);
        prod = prod.mul(fs2.sub(p_analog));
        poles.push(fs2.add(p_analog).div(fs2.sub(p_analog)));
        m += 2;
    }
    let k = warped.powi(order as i32) * C64::new(1.0, 0.0).div(prod).re;
    (poles, k)
}

/// Zeros, poles and gain of the digital Butterworth low-pass (`scipy.signal.butter(order, cutoff_hz,
/// fs=fs_hz, output='zpk')`). All zeros are at z = −1.
///
/// # Errors
/// Order outside `1..=64`, non-finite or non-positive rates, cut-off not below fs/2.
pub fn butter_lowpass_zpk(
    order: usize,
    cutoff_hz: f64,
    fs_hz: f64,
) -> Result<DigitalZpk, SignalError> {
    let wn = validate_design(order, cutoff_hz, fs_hz)?;
    let (poles, gain) = digital_poles(order, wn);
    Ok(DigitalZpk {
        zeros: vec![(-1.0, 0.0); order],
        poles: poles.iter().map(|p| (p.re, p.im)).collect(),
        gain,
    })
}

/// Second-order sections `[b0, b1, b2, a0 (= 1), a1, a2]` of the digital Butterworth low-pass of the
/// given order and cut-off (Hz) at sampling rate `fs_hz` (Hz), as
/// `scipy.signal.butter(order, cutoff_hz, fs=fs_hz, output='sos')` returns them: `⌈order/2⌉`
/// sections, the poles closest to the unit circle in the last section, the overall gain in the
/// first section's numerator. For odd orders one section carries the real pole and a pole at the
/// origin (`a2 = 0`), paired as `scipy.signal.zpk2sos(pairing='nearest')` pairs them.
///
/// Each section is `H_s(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`.
///
/// # Errors
/// Order outside `1..=64`, sampling rate or cut-off not finite and positive, cut-off not below
/// the Nyquist frequency `fs_hz / 2`.
pub fn butter_lowpass_sos(
    order: usize,
    cutoff_hz: f64,
    fs_hz: f64,
) -> Result<Vec<[f64; 6]>, SignalError> {
    let wn = validate_design(order, cutoff_hz, fs_hz)?;
    let (poles, k) = digital_poles(order, wn);
    Ok(zpk2sos_nearest(&poles, order, k))
}

/// Pole item after `_cplxreal`: one representative per conjugate pair (im > 0) or a real pole.
#[derive(Clone, Copy)]
enum PoleItem {
    Complex(C64),
    Real(f64),
}

impl PoleItem {
    fn abs(&self) -> f64 {
        match *self {
            PoleItem::Complex(c) => c.abs(),
            PoleItem::Real(r) => r.abs(),
        }
    }
    fn worst_key(&self) -> f64 {
        (1.0 - self.abs()).abs()
    }
}

fn argmin_by<T>(v: &[T], key: impl Fn(&T) -> f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, x) in v.iter().enumerate() {
        let kx = key(x);
        if best.is_none_or(|(_, b)| kx < b) {
            best = Some((i, kx));
        }
    }
    best.map(|(i, _)| i)
}

/// `scipy.signal.zpk2sos(z, p, k, pairing='nearest')` specialised to real zeros (the digital
/// Butterworth low-pass has `n_zeros` zeros at −1; odd orders get an extra pole and zero at 0).
fn zpk2sos_nearest(poles: &[C64], n_zeros: usize, k: f64) -> Vec<[f64; 6]> {
    // _cplxreal: classify with tolerance 100 eps |p|, keep im > 0 representatives, sort.
    let tol = 100.0 * f64::EPSILON;
    let mut complex: Vec<C64> = Vec::new();
    let mut real: Vec<f64> = Vec::new();
    for p in poles {
        if p.im.abs() <= tol * p.abs() {
            real.push(p.re);
        } else if p.im > 0.0 {
            complex.push(*p);
        }
    }
    let mut zeros: Vec<f64> = vec![-1.0; n_zeros];
    if poles.len() % 2 == 1 {
        real.push(0.0);
        zeros.push(0.0);
    }
    complex.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    real.sort_by(f64::total_cmp);
    zeros.sort_by(f64::total_cmp);
    let n_sections = poles.len().div_ceil(2);
    let mut items: Vec<PoleItem> = complex.into_iter().map(PoleItem::Complex).collect();
    items.extend(real.into_iter().map(PoleItem::Real));

    let nearest_zero = |zeros: &[f64], to: C64| -> usize {
        argmin_by(zeros, |z| C64::new(*z, 0.0).sub(to).abs()).expect("zeros remain")
    };

    let mut sos = vec![[0.0f64; 6]; n_sections];
    for si in (0..n_sections).rev() {
        let i1 = argmin_by(&items, PoleItem::worst_key).expect("poles remain");
        let p1 = items.remove(i1);
        let n_real_left = items
            .iter()
            .filter(|p| matches!(p, PoleItem::Real(_)))
            .count();
        let section = match p1 {
            PoleItem::Real(r1) if n_real_left == 0 => {
                // Special case (1): last remaining real pole, paired with the nearest real zero.
                let iz = nearest_zero(&zeros, C64::new(r1, 0.0));
                let z1 = zeros.remove(iz);
                [1.0, -z1, 0.0, 1.0, -r1, 0.0]
            }
            _ => {
                let (a1, a2, p1c) = match p1 {
                    PoleItem::Complex(c) => (-2.0 * c.re, c.re * c.re + c.im * c.im, c),
                    PoleItem::Real(r1) => {
                        let reals: Vec<(usize, f64)> = items
                            .iter()
                            .enumerate()
                            .filter_map(|(i, p)| match p {
                                PoleItem::Real(r) => Some((i, *r)),
                                _ => None,
                            })
                            .collect();
                        let j =
                            argmin_by(&reals, |(_, r)| (1.0 - r.abs()).abs()).expect("real pole");
                        let r2 = reals[j].1;
                        items.remove(reals[j].0);
                        (-(r1 + r2), r1 * r2, C64::new(r1, 0.0))
                    }
                };
                if zeros.is_empty() {
                    [0.0, 0.0, 1.0, 1.0, a1, a2]
                } else {
                    let iz = nearest_zero(&zeros, p1c);
                    let z1 = zeros.remove(iz);
                    if zeros.is_empty() {
                        [0.0, 1.0, -z1, 1.0, a1, a2]
                    } else {
                        let iz2 = nearest_zero(&zeros, p1c);
                        let z2 = zeros.remove(iz2);
                        [1.0, -(z1 + z2), z1 * z2, 1.0, a1, a2]
                    }
                }
            }
        };
        sos[si] = section;
    }
    for c in sos[0].iter_mut().take(3) {
        *c *= k;
    }
    sos
}

/// Transfer-function coefficients `(b, a)` (length `order + 1`, `a[0] = 1`) of the digital
/// Butterworth low-pass, as `scipy.signal.butter(order, cutoff_hz, fs=fs_hz)` returns them:
/// `H(z) = Σ b_i z⁻ⁱ / Σ a_i z⁻ⁱ`.
///
/// The polynomial form is numerically poor at high order or small `cutoff_hz / fs_hz` (poles
/// clustered near z = 1); prefer [`butter_lowpass_sos`] for filtering.
///
/// # Errors
/// As [`butter_lowpass_sos`].
pub fn butter_lowpass_ba(
    order: usize,
    cutoff_hz: f64,
    fs_hz: f64,
) -> Result<(Vec<f64>, Vec<f64>), SignalError> {
    let wn = validate_design(order, cutoff_hz, fs_hz)?;
    let (poles, k) = digital_poles(order, wn);
    // b = k * poly([-1] * N): binomial coefficients (exact in f64 for N <= 64? up to 2^53; use
    // the same repeated convolution numpy uses).
    let mut b = vec![1.0f64];
    for _ in 0..order {
        let mut nb = vec![0.0; b.len() + 1];
        for (i, c) in b.iter().enumerate() {
            nb[i] += c;
            nb[i + 1] += c; // -(-1) * c
        }
        b = nb;
    }
    for c in &mut b {
        *c *= k;
    }
    // a = poly(p): repeated complex convolution with [1, -p].
    let mut a = vec![C64::new(1.0, 0.0)];
    for p in &poles {
        let mut na = vec![C64::new(0.0, 0.0); a.len() + 1];
        for (i, c) in a.iter().enumerate() {
            na[i] = na[i].add(*c);
            na[i + 1] = na[i + 1].sub(c.mul(*p));
        }
        a = na;
    }
    Ok((b, a.iter().map(|c| c.re).collect()))
}
