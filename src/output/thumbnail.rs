//! What a run writes when it is one of many: everything `mgr run` writes, one picture (the
//! thumbnail a sweep's contact sheet shows), or no emit's files at all. A sweep's runs are
//! made for their metrics and a glance; the meshes, height maps, G-code and listings of every
//! run would cost more than the runs themselves.

use std::path::{Path, PathBuf};

use super::{drawing_of, drawing_png, placed_png, stone_png};
use crate::diag::Diagnostic;
use crate::eval::{Emit, Value};
use crate::making::Making;

pub const CODE_NO_SUCH_EMIT: &str = "mgr::run::no-such-emit";

/// Which of a run's emits are written.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Select {
    /// Every file of every emit.
    #[default]
    All,
    /// Only the PNG of the emit of this name (of the first emit when `None`).
    Thumbnail(Option<String>),
    /// No emit's files (the parameters and metrics are still written).
    Nothing,
}

/// `mgr::run::no-such-emit`: `message`, the help listing the program's emits `listed`.
pub fn no_such_emit(message: String, listed: &[&str]) -> Diagnostic {
    Diagnostic::error(CODE_NO_SUCH_EMIT, message).with_help(if listed.is_empty() {
        "add an `emit` to the program".to_string()
    } else {
        format!("its emits are {}", listed.join(", "))
    })
}

/// The PNG `mgr run` writes for an emit, made alone.
pub fn png(e: &Emit) -> Result<Vec<u8>, Diagnostic> {
    if let Value::Making(m) = &e.value {
        match m.as_ref() {
            Making::Carved(stone) => return stone_png(stone),
            Making::Placed(p) => return placed_png(p),
            _ => {}
        }
    }
    let (drawing, _) = drawing_of(e)?;
    drawing_png(&drawing)
}

/// Write `NAME.png` of the emit `name` (the first when `None`) into `dir`.
pub fn write(emits: &[Emit], name: Option<&str>, dir: &Path) -> Result<PathBuf, Diagnostic> {
    let chosen = match name {
        Some(n) => emits.iter().find(|e| e.name == n),
        None => emits.first(),
    };
    let Some(e) = chosen else {
        let listed: Vec<&str> = emits.iter().map(|e| e.name.as_str()).collect();
        let message = match name {
            Some(n) => format!("the program emits nothing named `{n}`"),
            None => "the program emits nothing to picture".to_string(),
        };
        return Err(no_such_emit(message, &listed));
    };
    let path = dir.join(format!("{}.png", e.name));
    super::write(&path, &png(e)?)?;
    Ok(path)
}
