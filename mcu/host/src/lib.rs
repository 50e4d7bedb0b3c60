//! Every step of `cybercar-mcu`, built for the host: the reference outputs of the emulator runs
//! (`scripts/mcu_report.py` loads this library with ctypes).

use std::ffi::{c_char, CString};
use std::sync::OnceLock;

macro_rules! export_all {
    ($($name:ident),* $(,)?) => {
        $(
            cybercar_mcu::export_step!($name);
            cybercar_mcu::export_init!($name);
        )*
    };
}

export_all!(
    tracking_f32,
    tracking_fix,
    path_following_eq34_f32,
    path_following_eq35_f32,
    path_following_eq34_fix,
    path_following_eq35_fix,
    polar_f32,
    polar_fix,
    cmsmc_f32,
    cmsmc_fix,
    switching_f32,
    pure_pursuit_f32,
    stanley_f32,
    kanayama_f32,
    lqr_f32,
    trajectory_sample_f32,
);

/// The step table, one line per step:
/// `name|scalar|input_kind|in,fields|out,fields|ctrl_size|ctrl_align`
/// (a NUL-terminated static string).
#[allow(unsafe_code)]
#[no_mangle]
pub extern "C" fn cybercar_mcu_steps() -> *const c_char {
    static TABLE: OnceLock<CString> = OnceLock::new();
    TABLE
        .get_or_init(|| {
            let mut t = String::new();
            for s in cybercar_mcu::STEPS {
                t.push_str(&format!(
                    "{}|{}|{}|{}|{}|{}|{}\n",
                    s.name, s.scalar, s.input_kind, s.inputs, s.outputs, s.ctrl_size, s.ctrl_align
                ));
            }
            CString::new(t).expect("step names have no NUL")
        })
        .as_ptr()
}
