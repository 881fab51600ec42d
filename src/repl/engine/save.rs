//! `:save` and `:show`'s files: where a derivation and a picture are written, and the writing.

use super::*;

impl Engine {
    /// `:save FILE`: `FILE.mgr`, a program that replays the derivation, and `FILE.json`, a
    /// record of it (`FILE`, `FILE.mgr` and `FILE.json` name the same pair).
    pub(super) fn cmd_save(&mut self, path: &str, span: Span) -> R<String> {
        let target = self.save_target(path, span)?;
        let Some(start) = &self.start else {
            return Err(no_current());
        };
        let mut steps = Vec::with_capacity(self.applied);
        for t in &self.steps[..self.applied] {
            steps.push(replay_step(t)?);
        }
        let d = Derivation {
            initial: start.shape.clone(),
            steps,
        };
        let stem = target
            .file_name()
            .map(|s| output_name(&s.to_string_lossy()))
            .unwrap_or_else(|| "derivation".into());
        let mgr = with_extension(&target, "mgr");
        let json = with_extension(&target, "json");
        if let Some(dir) = mgr.parent() {
            create_dir(dir)?;
        }
        write_file(&mgr, replay::to_program(&d, &stem).as_bytes())?;
        write_file(&json, replay::to_json(&d).as_bytes())?;
        Ok(format!(
            "saved the derivation ({} step{}) to {} and {}\n",
            d.steps.len(),
            if d.steps.len() == 1 { "" } else { "s" },
            self.show_path(&mgr),
            self.show_path(&json)
        ))
    }

    /// Where `:save NAME` writes, without its extension: an absolute path where it says, a
    /// relative one inside the output folder (never outside it: no `..`).
    pub(super) fn save_target(&self, path: &str, span: Span) -> R<PathBuf> {
        let p = Path::new(path);
        let ext = p.extension().map(|e| e.to_string_lossy().to_lowercase());
        let base = match ext.as_deref() {
            Some("mgr") | Some("json") => p.with_extension(""),
            None => p.to_path_buf(),
            Some(_) => {
                return Err(Diagnostic::error(
                    CODE_SAVE_FORMAT,
                    format!("cannot tell what to write from the name `{path}`"),
                )
                .with_label(span, "expected a name, or a `.mgr` or `.json` file")
                .with_help(
                    "`:save NAME` writes NAME.mgr, a program that replays the derivation, and NAME.json, a record of it",
                ))
            }
        };
        let named = base
            .file_name()
            .is_some_and(|n| !n.to_string_lossy().starts_with('.'));
        if !named {
            return Err(Diagnostic::error(
                CODE_BAD_FILE_NAME,
                format!("`{path}` does not name a file"),
            )
            .with_label(span, "this name")
            .with_help("e.g. `:save star` writes star.mgr and star.json in the output folder"));
        }
        if base.is_absolute() {
            return Ok(base);
        }
        let inside = base.components().all(|c| {
            matches!(
                c,
                std::path::Component::Normal(_) | std::path::Component::CurDir
            )
        });
        if !inside {
            return Err(Diagnostic::error(
                CODE_BAD_FILE_NAME,
                format!("`{path}` would be written outside the output folder"),
            )
            .with_label(span, "a relative name with `..`")
            .with_help(format!(
                "a relative name stays in the output folder `{}`; give an absolute path to write elsewhere",
                self.opts.out_dir.display()
            )));
        }
        Ok(self.opts.out_dir.join(base))
    }

    pub(super) fn write_picture(&self, stem: &str, p: &Picture) -> R<Vec<PathBuf>> {
        create_dir(&self.opts.out_dir)?;
        let svg = self.opts.out_dir.join(format!("{stem}.svg"));
        write_file(&svg, picture_to_svg(p, &SvgOptions::default()).as_bytes())?;
        let png = self.opts.out_dir.join(format!("{stem}.png"));
        write_file(&png, &picture_to_png(p, &PngOptions { size: 800 })?)?;
        Ok(vec![svg, png])
    }
}

/// A step as a derivation records it. A step that applied every distinct match at once is
/// recorded as one application of the rule's parallel form — the sum of the left sides at
/// those matches ⇒ the sum of the right sides, applied where it stands (the identity) — so
/// that the program `to_program` writes replays it exactly.
pub(super) fn replay_step(t: &Taken) -> R<Step> {
    if let Choice::One(k) = t.choice {
        return Ok(Step {
            rule: t.rule.clone(),
            index: k,
            transform: t.transforms[0],
            before: t.before.clone(),
            after: t.after.clone(),
        });
    }
    let (Design::Lines(before), Design::Lines(after)) = (&t.before, &t.after) else {
        return Ok(Step::plane_parallel(
            &t.rule,
            t.before.clone(),
            t.after.clone(),
        ));
    };
    Step::parallel(&t.rule, &t.transforms, before.clone(), after.clone()).map_err(|why| {
        Diagnostic::error(
            CODE_SAVE,
            format!(
                "cannot record the step `{}` for replay: {why}",
                t.describe()
            ),
        )
    })
}

/// `path` with `.ext` added to its whole name (`a.b` → `a.b.mgr`).
pub(super) fn with_extension(path: &Path, ext: &str) -> PathBuf {
    let mut name = path.as_os_str().to_os_string();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// A name `emit ... as "NAME"` accepts.
pub(super) fn output_name(stem: &str) -> String {
    let s: String = stem
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '-'
            }
        })
        .collect();
    let s = s.trim_start_matches('.').to_string();
    if s.is_empty() {
        "derivation".into()
    } else {
        s
    }
}

pub(super) fn check_file_name(name: &str, span: Span) -> R<()> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(Diagnostic::error(
            CODE_BAD_FILE_NAME,
            format!("`{name}` cannot name a picture"),
        )
        .with_label(span, "this name")
        .with_help("use letters, digits, `-`, `_` and `.`, e.g. `:show star-2`"))
    }
}

pub(super) fn create_dir(dir: &Path) -> R<()> {
    if dir.as_os_str().is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        Diagnostic::error(
            CODE_WRITE,
            format!("cannot create the folder `{}`: {e}", dir.display()),
        )
    })
}

pub(super) fn write_file(path: &Path, bytes: &[u8]) -> R<()> {
    std::fs::write(path, bytes).map_err(|e| {
        Diagnostic::error(
            CODE_WRITE,
            format!("cannot write `{}`: {e}", path.display()),
        )
    })
}
