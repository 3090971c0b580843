//! The loaders' file access, in one place (issue 32): what a scenario, a robot file or a URDF
//! may make chaoslab read. The core reads no files; the command line and the window hand the
//! loaders ([`crate::lab::scenario_from_text`], [`crate::lab::robot_from_text`]) a reader made
//! here for the file the user opened:
//! - a file it names (a scenario's `robot_file`, a URDF's meshes) must lie, once symbolic links
//!   are resolved, below the opened file's folder or the folder above it (the ROS layout:
//!   `urdf/` beside `meshes/`), or below a folder of `ROS_PACKAGE_PATH`;
//! - only regular files are read (not a folder, a device such as `/dev/zero`, a FIFO or a
//!   socket), and at most [`MAX_FILE_BYTES`] of them;
//! - the file the user names on the command line is read under the last two rules.
//!
//! Errors say which rule refused a file and never quote its contents.

use std::io::Read as _;
use std::path::{Path, PathBuf};

/// The most bytes any file the loaders read may have: a scenario, a robot file, a URDF, a mesh
/// (the largest mesh of the robots tried, Minitaur's OBJ, is 1.3 MB).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// A reader for the files one opened file may name.
#[derive(Debug, Clone)]
pub struct Access {
    roots: Vec<PathBuf>,
}

impl Access {
    /// The access of the file at `opened`: its folder, the folder above, `ROS_PACKAGE_PATH`.
    pub fn for_file(opened: &Path) -> Self {
        let dir = opened
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let mut roots = Vec::new();
        if let Ok(d) = dir.canonicalize() {
            if let Some(up) = d.parent() {
                roots.push(up.to_path_buf());
            }
            roots.push(d);
        }
        if let Some(paths) = std::env::var_os("ROS_PACKAGE_PATH") {
            roots.extend(
                std::env::split_paths(&paths)
                    .filter(|p| !p.as_os_str().is_empty())
                    .filter_map(|p| p.canonicalize().ok()),
            );
        }
        Self { roots }
    }

    /// The bytes of `path`, a file the opened file names, under the rules of this module.
    pub fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
        let real = resolve(path)?;
        if !self.roots.iter().any(|r| real.starts_with(r)) {
            let allowed: Vec<String> = self
                .roots
                .iter()
                .map(|r| format!("`{}`", r.display()))
                .collect();
            return Err(format!(
                "outside the folders an opened file may name ({}; README \"Files a scenario \
                 may read\")",
                allowed.join(", ")
            ));
        }
        read_regular(&real)
    }
}

/// The bytes of `path`, a file the user named: a regular file of at most [`MAX_FILE_BYTES`].
pub fn read_named(path: &Path) -> Result<Vec<u8>, String> {
    read_regular(&resolve(path)?)
}

/// [`read_named`] as UTF-8 text.
pub fn read_named_text(path: &Path) -> Result<String, String> {
    String::from_utf8(read_named(path)?).map_err(|_| "not a UTF-8 text file".to_string())
}

/// `path` with its symbolic links resolved, or why it cannot be: not found (the message starts
/// with "not found", which the mesh search reads), a link loop, or the system's reason.
fn resolve(path: &Path) -> Result<PathBuf, String> {
    path.canonicalize().map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => "not found".to_string(),
        _ if e.raw_os_error() == Some(40) => "a loop of symbolic links".to_string(),
        _ => e.to_string(),
    })
}

fn read_regular(real: &Path) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(real).map_err(|e| e.to_string())?;
    if meta.is_dir() {
        return Err("is a folder, not a file".into());
    }
    if !meta.is_file() {
        return Err("is not a regular file (a device, a FIFO or a socket): not read".into());
    }
    let too_big = || {
        format!(
            "is larger than the {} MiB a file may have",
            MAX_FILE_BYTES >> 20
        )
    };
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_big());
    }
    let file = std::fs::File::open(real).map_err(|e| e.to_string())?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_big());
    }
    Ok(bytes)
}
