//! The widest vectors this CPU has, for the blocked loops of the typed and
//! ℝⁿ ensembles. [`wide_fn!`] defines a function that calls an
//! `#[inline(always)]` body from inside a copy compiled for AVX-512 or AVX2
//! where the CPU has them (checked at run time, as the rigid body's ensemble
//! kernel checks), so the body's lane loops use 512- or 256-bit registers;
//! elsewhere (other CPUs, WebAssembly) it calls the body as it is. No copy
//! enables FMA, so none contracts a multiply and an add into one rounding:
//! the choice changes the speed, never a result. (A closure passed to one
//! generic wide function is not inlined into it: the copies must name the
//! body.)

/// `wide_fn!(pub fn name(a: A, b: B) => body);` defines `name`, which runs
/// `body(a, b)` with the widest vectors the CPU has (module docs).
macro_rules! wide_fn {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) => $body:ident) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx2")]
                fn avx512($($arg: $ty),*) {
                    $body($($arg),*);
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) {
                    $body($($arg),*);
                }
                if std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU was just checked to have AVX-512F.
                    #[allow(unsafe_code, reason = "a target-feature call, checked at run time")]
                    unsafe {
                        avx512($($arg),*);
                    }
                    return;
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU was just checked to have AVX2.
                    #[allow(unsafe_code, reason = "a target-feature call, checked at run time")]
                    unsafe {
                        avx2($($arg),*);
                    }
                    return;
                }
            }
            $body($($arg),*);
        }
    };
}

pub(crate) use wide_fn;
