//! The choice of instruction set, made once per process, and the one place that runs code
//! under it.
//!
//! The crate's hot paths are plain Rust over small arrays of lanes (`[f64; 4]`,
//! `[f64; 8]`). `dispatch!` runs such a body compiled for the chosen [`Path`]: on x86-64
//! the body is inlined into a function built with `#[target_feature]`, so the compiler
//! vectorizes the lanes in 256-bit (AVX2) or 512-bit (AVX-512F) registers; elsewhere, or on
//! the baseline path, it is the plain function. The one exception to plain Rust is the
//! four-lane sine and cosine of `trig.rs`, written with 256-bit intrinsics on the wide
//! paths (the compiler splits those lanes unevenly), in the scalar lane's order.
//! `dispatch_serial!` does the same for serial, latency-bound bodies (every hot path but
//! the batch: the closed forms, IK, dynamics, the leg experiment's loop, the walk tick),
//! but stops at AVX2, which ran them faster than AVX-512 (`SERIAL_WIDEST`).
//!
//! **The same bits on every path.** Rust never contracts `a * b + c` into a fused
//! multiply-add and never uses approximate instructions (reciprocal square roots) unless
//! asked; no code of this crate asks (no `mul_add` anywhere; the AVX2 path does not even
//! enable the FMA instructions, and on the AVX-512 path, which implies them, nothing
//! contracts). The wide paths therefore perform the same IEEE operations in the
//! same order as the baseline, only several lanes at a time, and every public function
//! returns the same bits on every path (tested through the command, `tests/kernel_paths.rs`
//! of `hexabot-cli`, and on the property inputs, `tests/kernel_paths.rs` here).
//!
//! **Forcing a path.** The environment variable [`KERNEL_ENV`] (`HEXABOT_KERNEL`), read
//! once on first use, names the path: `baseline`, `avx2` or `avx512`; unset or empty, the
//! fastest the processor has. A name this processor cannot run, or an unknown one, is not
//! obeyed: the process runs on the baseline path (always available, the same bits) and
//! [`selection`] returns the error, for the command to report.
//!
//! **Without the standard library** (`default-features = false`) there is no run-time
//! detection and no environment: a path is supported when the build enables its
//! instructions (`-C target-feature=+avx2`, …), and the path in use is the fastest of
//! those (the baseline on a microcontroller, or on x86-64 built for its baseline). It
//! gives the same bits as every other path, by the rule above.
//!
//! ```
//! use hexabot::kernels::dispatch::{path, selection, Path};
//! // whatever the processor and the environment, the path in use is one it can run
//! assert!(path().is_supported());
//! if let Ok(p) = selection() {
//!     assert_eq!(p, path());
//! }
//! assert_eq!("baseline".parse::<Path>(), Ok(Path::Baseline));
//! ```

use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::sync::atomic::{AtomicU8, Ordering};

/// The environment variable that forces a [`Path`]: `baseline`, `avx2` or `avx512` (read
/// by the standard build only).
pub const KERNEL_ENV: &str = "HEXABOT_KERNEL";

/// A code path: the instruction set the lane code is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Path {
    /// The target's baseline (x86-64: SSE2), two lanes per register.
    Baseline,
    /// x86-64 with AVX2: four lanes per register.
    Avx2,
    /// x86-64 with AVX-512F (and AVX2): eight lanes per register.
    Avx512,
}

impl Path {
    /// Every path, slowest first.
    pub const ALL: [Path; 3] = [Path::Baseline, Path::Avx2, Path::Avx512];

    /// The name used by [`KERNEL_ENV`].
    pub fn name(self) -> &'static str {
        match self {
            Path::Baseline => "baseline",
            Path::Avx2 => "avx2",
            Path::Avx512 => "avx512",
        }
    }

    /// Can this processor run the path? (Without the standard library: does the build
    /// enable its instructions?)
    pub fn is_supported(self) -> bool {
        match self {
            Path::Baseline => true,
            #[cfg(all(target_arch = "x86_64", feature = "std"))]
            Path::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(all(target_arch = "x86_64", feature = "std"))]
            Path::Avx512 => {
                std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("avx512f")
            }
            #[cfg(all(target_arch = "x86_64", not(feature = "std")))]
            Path::Avx2 => cfg!(target_feature = "avx2"),
            #[cfg(all(target_arch = "x86_64", not(feature = "std")))]
            Path::Avx512 => cfg!(all(target_feature = "avx2", target_feature = "avx512f")),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The paths this processor can run, slowest first (the baseline always).
    pub fn supported() -> Vec<Path> {
        Path::ALL.into_iter().filter(|p| p.is_supported()).collect()
    }

    /// The fastest path this processor can run.
    pub fn fastest() -> Path {
        Path::ALL
            .into_iter()
            .rev()
            .find(|p| p.is_supported())
            .unwrap_or(Path::Baseline)
    }

    fn code(self) -> u8 {
        match self {
            Path::Baseline => 1,
            Path::Avx2 => 2,
            Path::Avx512 => 3,
        }
    }

    /// The narrower of two paths (the one whose instructions the other has too).
    #[inline(always)]
    fn min(self, other: Path) -> Path {
        if other.code() < self.code() {
            other
        } else {
            self
        }
    }
}

impl core::fmt::Display for Path {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for Path {
    type Err = PathError;
    fn from_str(s: &str) -> Result<Self, PathError> {
        Path::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| PathError::Unknown { name: s.to_string() })
    }
}

/// Why the path named by [`KERNEL_ENV`] is not the one in use (the process then runs on
/// [`Path::Baseline`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// The name is none of `baseline`, `avx2`, `avx512`.
    #[error("{KERNEL_ENV}={name:?} names no code path: use baseline, avx2 or avx512")]
    Unknown {
        /// The value of the variable.
        name: String,
    },
    /// This processor lacks the instructions of the path.
    #[error("{KERNEL_ENV}={path}: this processor cannot run that path (it can run: {supported})")]
    Unsupported {
        /// The path asked for.
        path: Path,
        /// The paths it can run, comma-separated.
        supported: String,
    },
}

/// The path named by [`KERNEL_ENV`], or the fastest when it is unset or empty; the error
/// when the name is unknown or this processor cannot run it (read once per process).
/// Without the standard library: the fastest path the build enables, never an error.
#[cfg(feature = "std")]
pub fn selection() -> Result<Path, PathError> {
    static SELECTION: std::sync::OnceLock<Result<Path, PathError>> = std::sync::OnceLock::new();
    SELECTION
        .get_or_init(|| select(&std::env::var(KERNEL_ENV).unwrap_or_default()))
        .clone()
}

/// The path named by [`KERNEL_ENV`], or the fastest when it is unset or empty; the error
/// when the name is unknown or this processor cannot run it (read once per process).
/// Without the standard library: the fastest path the build enables, never an error.
#[cfg(not(feature = "std"))]
pub fn selection() -> Result<Path, PathError> {
    Ok(Path::fastest())
}

/// The path a value of [`KERNEL_ENV`] asks for (empty: the fastest).
#[cfg(feature = "std")]
fn select(name: &str) -> Result<Path, PathError> {
    if name.is_empty() {
        return Ok(Path::fastest());
    }
    let path: Path = name.parse()?;
    if path.is_supported() {
        Ok(path)
    } else {
        let supported = Path::supported()
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(", ");
        Err(PathError::Unsupported { path, supported })
    }
}

/// The path in use: [`selection`], or [`Path::Baseline`] when it is an error.
#[inline(always)]
pub fn path() -> Path {
    // a cached byte: one relaxed load per call on the hot paths, the first call out of line
    match PATH_CODE.load(Ordering::Relaxed) {
        1 => Path::Baseline,
        2 => Path::Avx2,
        3 => Path::Avx512,
        _ => first_path(),
    }
}

static PATH_CODE: AtomicU8 = AtomicU8::new(0);

#[cold]
#[inline(never)]
fn first_path() -> Path {
    let p = selection().unwrap_or(Path::Baseline);
    PATH_CODE.store(p.code(), Ordering::Relaxed);
    p
}

/// Run an expression compiled for the [`path`] in use: `dispatch!(g.kinematics_of(q))`.
/// The expression becomes an `#[inline(always)]` closure handed to [`run`], so all of it
/// is compiled into the wide function (a plain closure with three callers would stay out
/// of line, compiled for the baseline). It should call `#[inline(always)]` lane code.
macro_rules! dispatch {
    ($body:expr) => {
        $crate::kernels::dispatch::run(
            #[inline(always)]
            || $body,
        )
    };
}
pub(crate) use dispatch;

/// [`dispatch!`] for serial, latency-bound code: one configuration at a time, each step
/// waiting on the last, lanes the compiler cannot fill eight at a time (every hot path
/// but the batch). It runs on the [`path`] in use or on [`SERIAL_WIDEST`], whichever
/// is narrower. The same bits either way: every path gives them.
macro_rules! dispatch_serial {
    ($body:expr) => {
        $crate::kernels::dispatch::run_up_to(
            $crate::kernels::dispatch::SERIAL_WIDEST,
            #[inline(always)]
            || $body,
        )
    };
}
pub(crate) use dispatch_serial;

/// The widest path [`dispatch_serial!`] takes: AVX2. Built for AVX-512, the leg
/// experiment's loop ran 5–12 % slower than built for AVX2 on an Ice Lake Xeon, the walk
/// tick about 2× (compares through mask registers, spilled and reloaded; longer
/// encodings; no lanes to fill beyond four), so serial dispatch stops at AVX2.
pub(crate) const SERIAL_WIDEST: Path = Path::Avx2;

/// Run `body` compiled for the [`path`] in use (through [`dispatch!`], which makes the
/// closure `#[inline(always)]`).
#[inline(always)]
pub(crate) fn run<R>(body: impl FnOnce() -> R) -> R {
    run_up_to(Path::Avx512, body)
}

/// Run `body` compiled for the [`path`] in use or `widest`, whichever is narrower
/// (`widest` a constant, so the wider arms fold away).
#[inline(always)]
pub(crate) fn run_up_to<R>(widest: Path, body: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    match path().min(widest) {
        // SAFETY: `path()` returns a wide path only when `Path::is_supported` found its
        // instructions on this processor.
        Path::Avx512 => return unsafe { on_avx512(body) },
        Path::Avx2 => return unsafe { on_avx2(body) },
        Path::Baseline => {}
    }
    body()
}

/// `body` inlined into a function compiled with AVX2 (and not FMA: see the module).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn on_avx2<R>(body: impl FnOnce() -> R) -> R {
    body()
}

/// `body` inlined into a function compiled with AVX-512F and AVX2 (FMA is implied by
/// AVX-512F, but nothing is contracted: see the module).
///
/// # Safety
/// The processor must support AVX-512F and AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2")]
unsafe fn on_avx512<R>(body: impl FnOnce() -> R) -> R {
    body()
}
