//! Run-time choice of the vector unit for the per-node loops: the release binary runs on any
//! x86-64, and a loop written as plain element-wise Rust is compiled three times (AVX-512,
//! AVX2 + FMA, baseline SSE2) and dispatched by what the CPU reports. LLVM does not contract
//! `a * b + c` into a fused multiply-add on its own, so every variant performs the same IEEE
//! operations and gives the same bits; only the vector width differs.

use std::sync::OnceLock;

/// A vector unit of the CPU, as the kernels use it ([`Isa::detect`] is cheap: the standard
/// library caches what the CPU reports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// 8 bonds per vector, 14-bit estimate, two Newton steps.
    Avx512,
    /// 4 bonds per vector, 12-bit estimate, three Newton steps.
    Avx2,
    /// Scalar, exact sqrt and division.
    Portable,
}

impl Isa {
    /// Every vector unit, widest first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Portable];

    /// The unit the kernels run on: the best this CPU has, or the one [`Isa::force`] chose.
    pub fn detect() -> Isa {
        forced().unwrap_or_else(Isa::best)
    }

    /// The best this CPU has.
    pub fn best() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }

    /// Doubles per vector register (1 for the scalar path).
    pub fn width(self) -> usize {
        match self {
            Isa::Avx512 => 8,
            Isa::Avx2 => 4,
            Isa::Portable => 1,
        }
    }

    /// Its name in summary.json, checkpoints and `--isa`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Portable => "portable",
        }
    }

    /// The unit of that name.
    pub fn from_name(name: &str) -> Option<Isa> {
        Isa::ALL.into_iter().find(|isa| isa.name() == name)
    }

    /// Runs every kernel of this process on `self` (to reproduce, bit for bit, a run made on
    /// another CPU). Refused if this CPU lacks it, or if another unit was forced before.
    pub fn force(self) -> Result<(), String> {
        if self.width() > Isa::best().width() {
            return Err(format!(
                "--isa {}: this CPU does not have it (the best it has is {})",
                self.name(),
                Isa::best().name()
            ));
        }
        force(self)
    }
}

/// The vector unit `--isa` chose for this process, if any.
static FORCED: OnceLock<Isa> = OnceLock::new();

/// The forced vector unit, if one was forced.
pub fn forced() -> Option<Isa> {
    FORCED.get().copied()
}

/// Caps every kernel of this process at `isa` (the checks that it exists are the caller's:
/// [`Isa::force`]). Forcing the same unit twice is fine; another one is refused.
pub(crate) fn force(isa: Isa) -> Result<(), String> {
    match FORCED.get_or_init(|| isa) {
        set if *set == isa => Ok(()),
        set => Err(format!(
            "--isa {}: {} was already forced in this process",
            isa.name(),
            set.name()
        )),
    }
}

/// Whether no unit narrower than `isa` was forced.
fn allowed(isa: Isa) -> bool {
    forced().is_none_or(|f| isa.width() <= f.width())
}

/// Whether this CPU has the AVX-512 subset the per-node loops use (F, DQ for 64-bit integer
/// multiplies and conversions, VL), and no narrower unit was forced.
#[cfg(target_arch = "x86_64")]
pub fn has_avx512() -> bool {
    allowed(Isa::Avx512)
        && std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512dq")
        && std::arch::is_x86_feature_detected!("avx512vl")
}

/// Whether this CPU has AVX2 and FMA, and the baseline was not forced.
#[cfg(target_arch = "x86_64")]
pub fn has_avx2() -> bool {
    allowed(Isa::Avx2)
        && std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
}

/// `multiversion!(pub fn name(args...) -> R => generic);` defines `name`, which calls the
/// `#[inline(always)]` function `generic` compiled for the best vector unit this CPU has.
macro_rules! multiversion {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? => $generic:path) => {
        $(#[$meta])*
        #[allow(clippy::too_many_arguments)]
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
                #[allow(clippy::too_many_arguments)]
                fn avx512($($arg: $ty),*) $(-> $ret)? {
                    $generic($($arg),*)
                }
                #[target_feature(enable = "avx2,fma")]
                #[allow(clippy::too_many_arguments)]
                fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $generic($($arg),*)
                }
                if $crate::simd::has_avx512() {
                    // SAFETY: the CPU has these features.
                    return unsafe { avx512($($arg),*) };
                }
                if $crate::simd::has_avx2() {
                    // SAFETY: the CPU has these features.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $generic($($arg),*)
        }
    };
}
pub(crate) use multiversion;
