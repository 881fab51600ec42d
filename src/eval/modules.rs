//! Finding the modules a program `use`s: the standard library shipped inside the binary, then
//! `.mgr` files beside the program.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile};
use crate::syntax::ast::UseTarget;

/// The standard library, embedded at build time: `use NAME` finds `stdlib/NAME.mgr`.
pub const STDLIB: &[(&str, &str)] = &[
    ("addition", include_str!("../../stdlib/addition.mgr")),
    (
        "constructions",
        include_str!("../../stdlib/constructions.mgr"),
    ),
    ("curving", include_str!("../../stdlib/curving.mgr")),
    ("extrusion", include_str!("../../stdlib/extrusion.mgr")),
    ("placement", include_str!("../../stdlib/placement.mgr")),
    ("rotation", include_str!("../../stdlib/rotation.mgr")),
    ("subtraction", include_str!("../../stdlib/subtraction.mgr")),
    (
        "tessellation",
        include_str!("../../stdlib/tessellation.mgr"),
    ),
    ("translation", include_str!("../../stdlib/translation.mgr")),
];

pub struct ModuleSource {
    /// Identity of the module (so that each is evaluated once): `stdlib:NAME` or its path.
    pub key: String,
    pub file: Arc<SourceFile>,
}

/// Resolves `use` targets relative to the directory of the importing file.
#[derive(Default)]
pub struct Loader {
    /// Where a program given as text (REPL, tests) looks for its files.
    pub base_dir: Option<PathBuf>,
}

impl Loader {
    fn dir_of(&self, importer: &SourceFile) -> PathBuf {
        let p = Path::new(&importer.name);
        match p.parent() {
            Some(d) if p.is_file() => d.to_path_buf(),
            _ => self.base_dir.clone().unwrap_or_else(|| PathBuf::from(".")),
        }
    }

    /// A data file (a tool table) named relative to the program that reads it.
    pub fn read_beside(
        &self,
        rel: &str,
        importer: &SourceFile,
    ) -> Result<Arc<SourceFile>, Diagnostic> {
        let path = self.dir_of(importer).join(rel);
        if !path.is_file() {
            return Err(Diagnostic::error(
                "mgr::module::not-found",
                format!("cannot find the file `{rel}`"),
            )
            .with_help("a file a program reads is named relative to the program"));
        }
        read(&path).map(|m| m.file)
    }

    pub fn resolve(
        &self,
        target: &UseTarget,
        importer: &SourceFile,
    ) -> Result<ModuleSource, Diagnostic> {
        match target {
            UseTarget::Module(name) => {
                if let Some((_, text)) = STDLIB.iter().find(|(n, _)| *n == name.name) {
                    return Ok(ModuleSource {
                        key: format!("stdlib:{}", name.name),
                        file: SourceFile::new(format!("stdlib/{}.mgr", name.name), *text),
                    });
                }
                let path = self.dir_of(importer).join(format!("{}.mgr", name.name));
                if path.is_file() {
                    return read(&path);
                }
                let known: Vec<&str> = STDLIB.iter().map(|(n, _)| *n).collect();
                if let Some(close) = known
                    .iter()
                    .find(|k| super::check::distance(&name.name, k) <= 2)
                {
                    return Err(Diagnostic::error(
                        "mgr::module::not-found",
                        format!("there is no module `{}`", name.name),
                    )
                    .with_help(format!("did you mean `{close}`?")));
                }
                Err(Diagnostic::error(
                    "mgr::module::not-found",
                    format!("there is no module `{}`", name.name),
                )
                .with_help(format!(
                    "the standard library has {}; a module of your own is a file `{}.mgr` beside the program",
                    known.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", "),
                    name.name
                )))
            }
            UseTarget::File(lit) => {
                let path = self.dir_of(importer).join(&lit.value);
                if path.is_file() {
                    read(&path)
                } else if path.exists() {
                    // A device (`/dev/zero`) or a folder: there is something, but no text.
                    Err(Diagnostic::error(
                        "mgr::module::unreadable",
                        format!(
                            "`{}` is not a regular file (a folder, a device or a pipe)",
                            lit.value
                        ),
                    )
                    .with_help("`use \"...\"` reads a `.mgr` program file"))
                } else {
                    Err(Diagnostic::error(
                        "mgr::module::not-found",
                        format!("cannot find the file `{}`", lit.value),
                    )
                    .with_help("a path in `use \"...\"` is relative to the file that uses it"))
                }
            }
        }
    }
}

fn read(path: &Path) -> Result<ModuleSource, Diagnostic> {
    let len = std::fs::metadata(path).map_or(0, |m| m.len());
    crate::memory::reserve(&format!("reading `{}`", path.display()), len as usize)?;
    let text = std::fs::read_to_string(path).map_err(|e| {
        Diagnostic::error(
            "mgr::module::unreadable",
            format!("cannot read `{}`: {e}", path.display()),
        )
    })?;
    let key = std::fs::canonicalize(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string();
    Ok(ModuleSource {
        key,
        file: SourceFile::new(path.display().to_string(), text),
    })
}
