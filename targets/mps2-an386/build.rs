//! Put `memory.x` where the linker (cortex-m-rt's `link.x`) finds it, and link the `f64`
//! soft-float routines of the Arm GNU toolchain's libgcc when it is installed.
//!
//! **Soft-float.** The M4F's FPU is single precision, so every `f64` operation is a call to an
//! `__aeabi_d*` routine. Rust's `compiler_builtins` implements them in portable Rust (measured
//! on this firmware: ≈ 100 Thumb-2 instructions per `__aeabi_dadd`, 79 per `dmul`, 125 per
//! `ddiv`); libgcc's are hand-written Thumb-2 assembly (`ieee754-df.S`). Both are IEEE 754
//! correctly rounded (round to nearest, ties to even) for add, subtract, multiply, divide, the
//! comparisons and the integer conversions, so the results are the same bits — the PIL digest
//! check proves it on every run. The objects are extracted from the multilib `libgcc.a` of
//! `arm-none-eabi-gcc -mthumb -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16` (Debian:
//! `apt-get install gcc-arm-none-eabi`) and given to the linker as objects, so their strong
//! definitions are used and compiler_builtins' are not pulled in. libgcc is covered by the GCC
//! Runtime Library Exception. Without the toolchain (or with `SSTO_PIL_RUST_SOFTFLOAT=1`) the
//! firmware keeps compiler_builtins' routines and the build says so.
use std::{env, fs, path::Path, path::PathBuf, process::Command};

/// libgcc members with the `f64` routines the kernel calls.
const MEMBERS: [&str; 6] = [
    "_arm_addsubdf3.o",
    "_arm_muldivdf3.o",
    "_arm_cmpdf2.o",
    "_arm_unorddf2.o",
    "_arm_fixdfsi.o",
    "_arm_fixunsdfsi.o",
];

fn libgcc_objects(out: &Path) -> Result<Vec<PathBuf>, String> {
    let lib = Command::new("arm-none-eabi-gcc")
        .args([
            "-mthumb",
            "-mcpu=cortex-m4",
            "-mfloat-abi=hard",
            "-mfpu=fpv4-sp-d16",
            "-print-libgcc-file-name",
        ])
        .output()
        .map_err(|e| format!("arm-none-eabi-gcc: {e}"))?;
    let lib = String::from_utf8_lossy(&lib.stdout).trim().to_string();
    if !Path::new(&lib).is_file() {
        return Err(format!("no libgcc.a ({lib:?})"));
    }
    let dir = out.join("libgcc");
    fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let st = Command::new("arm-none-eabi-ar")
        .arg("x")
        .arg(&lib)
        .args(MEMBERS)
        .current_dir(&dir)
        .status()
        .map_err(|e| format!("arm-none-eabi-ar: {e}"))?;
    if !st.success() {
        return Err(format!("arm-none-eabi-ar x {lib}: {st}"));
    }
    // libgcc's `__divdf3` divides bit by bit (measured 564 instructions per call against
    // compiler_builtins' 122): hide it (and its aeabi alias) in the object, so that the
    // linker takes compiler_builtins' division for the then undefined `__aeabi_ddiv`.
    let muldiv = dir.join("_arm_muldivdf3.o");
    let st = Command::new("arm-none-eabi-objcopy")
        .args([
            "--localize-symbol=__aeabi_ddiv",
            "--localize-symbol=__divdf3",
        ])
        .arg(&muldiv)
        .status()
        .map_err(|e| format!("arm-none-eabi-objcopy: {e}"))?;
    if !st.success() {
        return Err(format!("arm-none-eabi-objcopy {}: {st}", muldiv.display()));
    }
    println!("cargo:rerun-if-changed={lib}");
    Ok(MEMBERS.iter().map(|m| dir.join(m)).collect())
}

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap_or_default());
    if fs::copy("memory.x", out.join("memory.x")).is_err() {
        println!("cargo:warning=cannot copy memory.x to OUT_DIR");
    }
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=SSTO_PIL_RUST_SOFTFLOAT");
    if env::var_os("SSTO_PIL_RUST_SOFTFLOAT").is_some_and(|v| v == "1") {
        return;
    }
    match libgcc_objects(&out) {
        Ok(objs) => {
            for o in objs {
                println!("cargo:rustc-link-arg={}", o.display());
            }
        }
        Err(why) => {
            println!("cargo:warning=f64 soft-float: compiler_builtins (slower; {why})");
        }
    }
}
