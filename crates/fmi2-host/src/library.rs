//! An FMU's shared library and the table of its functions.

use std::path::Path;

use fmi2_ffi::Functions;

/// A loaded shared library and its function table; the table is valid while the library is.
pub struct Library {
    functions: Functions,
    // Last: dropped (unloaded) after everything that might still point into it.
    _library: libloading::Library,
}

impl Library {
    /// Load `path` and look up every FMI 2.0 Co-Simulation function.
    pub fn load(path: &Path) -> Result<Library, String> {
        // SAFETY: loading runs the library's initialisers; an FMU binary is trusted code.
        let library = unsafe { libloading::Library::new(path) }.map_err(|e| format!("{}: {e}", path.display()))?;
        // SAFETY: every symbol looked up is an FMI 2.0 function of fmi2FunctionTypes.h's type,
        // and the table lives no longer than the library (both are fields of the result).
        let functions = unsafe {
            Functions::from_symbols(|name| {
                library.get::<*const std::ffi::c_void>(name.as_bytes()).ok().map(|symbol| *symbol)
            })
        }
        .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Library { functions, _library: library })
    }

    pub fn functions(&self) -> &Functions {
        &self.functions
    }
}
