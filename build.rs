//! Build script: make the binary find the libpython it was built against.
//!
//! pyo3 links `libpython3.x.so`, but on machines with several Pythons (pyenv beside
//! Debian's) the dynamic loader may pick another copy at run time; the embedded
//! interpreter then reports the wrong `sys.prefix` and cannot import libsumo. An
//! rpath to the build interpreter's `LIBDIR` pins the right one without the user
//! setting `LD_LIBRARY_PATH`.

fn main() {
    let config = pyo3_build_config::get();
    if let Some(lib_dir) = config.lib_dir() {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib_dir}");
    }
    if let Some(exe) = config.executable() {
        // Where the project environment is, for the bridge to add its site-packages.
        println!("cargo:rustc-env=LANEGAME_BUILD_PYTHON={exe}");
    }
    println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
    println!("cargo:rerun-if-changed=build.rs");
}
