//! Opening a recording in the rerun viewer, when one is installed.

use std::ffi::OsString;
use std::path::Path;

use crate::RecordError;

/// Starts the rerun viewer on `path` (`rerun FILE`) if `rerun` is on the
/// PATH; otherwise explains how to install the matching viewer.
pub fn spawn_viewer(path: &Path) -> Result<std::process::Child, RecordError> {
    spawn_viewer_with_search_path(path, std::env::var_os("PATH"))
}

/// [`spawn_viewer`] with an explicit search path, so tests need not change
/// the process environment.
pub fn spawn_viewer_with_search_path(
    path: &Path,
    search_path: Option<OsString>,
) -> Result<std::process::Child, RecordError> {
    let executable = if cfg!(windows) { "rerun.exe" } else { "rerun" };
    let viewer = search_path
        .iter()
        .flat_map(std::env::split_paths)
        .map(|dir| dir.join(executable))
        .find(|candidate| candidate.is_file())
        .ok_or_else(|| RecordError::ViewerNotFound {
            path: path.display().to_string(),
        })?;
    std::process::Command::new(&viewer)
        .arg(path)
        .spawn()
        .map_err(|source| RecordError::ViewerSpawn {
            viewer: viewer.display().to_string(),
            source,
        })
}
