//! The derivation commands: `:matches`, `:apply`, `:undo`, `:redo`, `:history`.

use super::*;

impl Engine {
    pub(super) fn cmd_matches(&mut self, name: &str, span: Span) -> R<String> {
        let rule = self.rule(name, span)?;
        let cur = self.current_for(&rule, span)?;
        let m = rule_matches(&rule, &cur).map_err(|msg| {
            Diagnostic::error(EMPTY_DESIGN, msg).with_label(span, "nothing to match")
        })?;
        let count = m.transforms.len();
        let mut s = format!(
            "rule `{name}` ({}): {count} match{} on the current shape, {} distinct subshape{}\n",
            rule.group.describe(),
            if count == 1 { "" } else { "es" },
            m.subshapes,
            if m.subshapes == 1 { "" } else { "s" },
        );
        if count == 0 {
            return Ok(s);
        }
        s.push_str("  match  transformation [[a, b, tx], [c, d, ty]]\n");
        for (k, t) in m.transforms.iter().enumerate().take(MAX_LISTED) {
            let sub = m.subshape_of[k];
            if k == 0 || m.subshape_of[k - 1] != sub {
                let n = m.subshape_of.iter().filter(|&&x| x == sub).count();
                s.push_str(&format!(
                    "  subshape {sub}: {n} transformation{}\n",
                    if n == 1 { "" } else { "s" }
                ));
            }
            s.push_str(&format!(
                "  {k:>5}  {}  {}\n",
                matrix(t),
                describe_transform(t)
            ));
        }
        if count > MAX_LISTED {
            s.push_str(&format!(
                "  ... and {} more (the picture shows every subshape)\n",
                count - MAX_LISTED
            ));
        }
        let firsts = first_of_each(&m);
        let colours: Vec<String> = (0..m.subshapes.min(COLOUR_NAMES.len()))
            .map(|j| format!("{j} {}", COLOUR_NAMES[j]))
            .collect();
        s.push_str(&format!(
            "colours: subshape {}{}\n",
            colours.join(", "),
            if m.subshapes > COLOUR_NAMES.len() {
                ", then again from blue"
            } else {
                ""
            }
        ));
        // Larger parts first, so that a small part drawn over a larger one (an emergent
        // square inside two drawn ones) stays visible on top of it.
        let mut parts: Vec<(usize, Shape)> = firsts
            .iter()
            .enumerate()
            .map(|(j, t)| (j, lhs_outline(&rule, t)))
            .collect();
        let size = |s: &Shape| {
            let b = s.bounds();
            (b.hi - b.lo).length()
        };
        parts.sort_by(|a, b| size(&b.1).total_cmp(&size(&a.1)).then(a.0.cmp(&b.0)));
        let mut picture = Picture::new().with_title(format!("matches of {name}"));
        picture.push(Style::Reference, cur.outline().elements());
        // Each part drawn narrower than the one before, so an edge that two subshapes share
        // shows both colours (the later one inside the earlier) instead of the last alone.
        let n = parts.len();
        for (rank, (j, part)) in parts.into_iter().enumerate() {
            let colour = (j % COLOUR_NAMES.len()) as u8;
            let width = 1.0 + 2.0 * (n - 1 - rank) as f64 / (n.max(2) - 1) as f64;
            let mut elements = part.elements();
            for e in &mut elements {
                e.weight = width;
            }
            picture.push(Style::Highlight(colour), elements);
        }
        let paths = self.write_picture(&format!("matches-{name}"), &picture)?;
        s.push_str(&format!("wrote {}\n", self.show_paths(&paths)));
        Ok(s)
    }

    pub(super) fn cmd_apply(
        &mut self,
        name: &str,
        span: Span,
        which: Option<(&str, Span)>,
    ) -> R<String> {
        let rule = self.rule(name, span)?;
        let all = matches!(which, Some(("all", _)));
        let k = match which {
            None => 0,
            Some(("all", _)) => 0,
            Some((w, wspan)) => w.parse::<usize>().map_err(|_| {
                Diagnostic::error(
                    CODE_BAD_ARGUMENT,
                    format!("`{w}` is neither a match number nor `all`"),
                )
                .with_label(wspan, "expected 0, 1, 2, ... or `all`")
                .with_help(format!(
                    "`:apply {name} 2` applies match 2; `:apply {name} all` every distinct match at once; `:matches {name}` lists them"
                ))
            })?,
        };
        let cur = self.current_for(&rule, span)?;
        let m = rule_matches(&rule, &cur).map_err(|msg| {
            Diagnostic::error(EMPTY_DESIGN, msg).with_label(span, "nothing to match")
        })?;
        if m.transforms.is_empty() {
            return Err(Diagnostic::error(
                CODE_NO_MATCH,
                format!(
                    "rule `{name}` does not match: no {} copy of its left side is part of the current shape",
                    rule.group.describe()
                ),
            )
            .with_label(span, "no match")
            .with_help("look at the shape with `:show`, or try a larger group (`similarity`, reflections)"));
        }
        let (choice, transforms, after) = if all {
            let ts = first_of_each(&m);
            let after = design::apply_all_at(&rule, &cur, &ts);
            (Choice::All(ts.len()), ts, after)
        } else {
            let Some(t) = m.transforms.get(k) else {
                let (_, wspan) = which.unwrap_or((name, span));
                return Err(Diagnostic::error(
                    CODE_NO_SUCH_MATCH,
                    format!(
                        "rule `{name}` has {} match{} here, numbered 0 to {}",
                        m.transforms.len(),
                        if m.transforms.len() == 1 { "" } else { "es" },
                        m.transforms.len() - 1
                    ),
                )
                .with_label(wspan, "no such match")
                .with_help(format!("`:matches {name}` lists them")));
            };
            let after = design::apply_at(&rule, &cur, t);
            (Choice::One(k), vec![*t], after)
        };
        let after = after.map_err(|why| {
            Diagnostic::error(design::CODE_MIXED, why).with_label(span, "this rule")
        })?;
        let added = after.elements_not_in(&cur);
        let removed = cur.elements_not_in(&after);
        let taken = Taken {
            rule,
            choice,
            transforms,
            before: cur,
            after: after.clone(),
        };
        let mut s = String::new();
        let dropped = self.steps.len() - self.applied;
        if dropped > 0 {
            s.push_str(&if dropped == 1 {
                "(the undone step can no longer be redone)\n".to_string()
            } else {
                format!("(the {dropped} undone steps can no longer be redone)\n")
            });
        }
        self.steps.truncate(self.applied);
        s.push_str(&format!(
            "step {}: {} → {} ({} added, {} removed)\n",
            self.applied + 1,
            taken.describe(),
            after.summary(),
            elements(added),
            elements(removed)
        ));
        self.steps.push(taken);
        self.applied += 1;
        self.bind_current();
        Ok(s)
    }

    pub(super) fn cmd_undo(&mut self) -> R<String> {
        if self.applied == 0 {
            return Err(
                Diagnostic::error(CODE_NOTHING_TO_UNDO, "there is no step to undo").with_help(
                    if self.start.is_some() {
                        "the derivation is at its initial shape"
                    } else {
                        "no derivation has started: `:current EXPR` starts one"
                    },
                ),
            );
        }
        self.applied -= 1;
        let t = &self.steps[self.applied];
        let s = format!(
            "undid step {} ({}); current shape: {}\n",
            self.applied + 1,
            t.describe(),
            t.before.summary()
        );
        self.bind_current();
        Ok(s)
    }

    pub(super) fn cmd_redo(&mut self) -> R<String> {
        if self.applied == self.steps.len() {
            return Err(
                Diagnostic::error(CODE_NOTHING_TO_REDO, "there is no undone step to redo")
                    .with_help("`:undo` takes a step back; `:redo` then takes it again"),
            );
        }
        let t = &self.steps[self.applied];
        let s = format!(
            "redid step {} ({}); current shape: {}\n",
            self.applied + 1,
            t.describe(),
            t.after.summary()
        );
        self.applied += 1;
        self.bind_current();
        Ok(s)
    }

    pub(super) fn cmd_history(&self) -> String {
        let Some(start) = &self.start else {
            return "no derivation yet: start one with `:current EXPR`\n".into();
        };
        let mark = |k: usize| if k == self.applied { "*" } else { " " };
        let mut s = format!(
            "{} 0  start: {} ({})\n",
            mark(0),
            start.shape.summary(),
            start.origin
        );
        for (i, t) in self.steps.iter().enumerate() {
            let k = i + 1;
            s.push_str(&format!(
                "{} {k}  {} → {}{}\n",
                mark(k),
                t.describe(),
                t.after.summary(),
                if k > self.applied { " (undone)" } else { "" }
            ));
        }
        s
    }
}

/// The lines a picture draws of the left side of `rule` under `t` (a plane rule's region by
/// its boundary).
fn lhs_outline(rule: &Rule, t: &Similarity) -> Shape {
    match &rule.planes {
        Some(p) => p.lhs.transform(t).boundary(),
        None => rule.lhs.transform(t),
    }
}
