//! The robots of example-robot-data for the benches, located at run time, never copied into the
//! repository: `$ESG_ROBOTS_DIR` (the `robots` directory of example-robot-data), else the installed
//! package as `.venv/bin/python` sees it (as tests/python/conftest.py does).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `robots` directory of example-robot-data: `$ESG_ROBOTS_DIR`, else asked of `.venv/bin/python`.
pub fn robots_dir() -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os("ESG_ROBOTS_DIR") {
        let dir = PathBuf::from(dir);
        return if dir.is_dir() { Ok(dir) } else { Err(format!("ESG_ROBOTS_DIR={} is not a directory", dir.display())) };
    }
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    let script = "import importlib.metadata as m; \
                  print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots'))";
    let out = Command::new(&python).args(["-c", script]).output().map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        return Err(format!("{} cannot locate example-robot-data: {}", python.display(), String::from_utf8_lossy(&out.stderr).trim()));
    }
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if dir.is_dir() {
        Ok(dir)
    } else {
        Err(format!("example-robot-data's robots directory {} does not exist", dir.display()))
    }
}
