//! A line's words sorted by what they do — LinuxCNC's modal groups and value words — with two
//! words of one group, a letter twice, or a word the native reader does not take refused.
//! Applying them, in LinuxCNC's order of execution, is the reader's job (`native`).

use super::build::Motion;
use super::source::Problem;
use super::words::{refusal, Word};

/// The words this reader takes, for help texts.
pub const SUPPORTED: &str = "the native reader takes G0 G1 G2 G3 G4 G10 L2/L20 G17 G18 G19 G20 \
    G21 G28 G28.1 G30 G30.1 G40 G43 G43.1 G49 G53 G54-G59.3 G61 G61.1 G64 G73 G80 G81 G82 G83 \
    G85 G89 G90 G91 G90.1 G91.1 G92 G92.1 G92.2 G92.3 G94 G98 G99, M0 M1 M2 M3 M4 M5 M6 M7 M8 \
    M9 M30 M60, and the words D F H I J K L N P Q R S T X Y Z; `--reader linuxcnc` reads the \
    rest of LinuxCNC's language with its own interpreter";

/// A motion mode: a move, or a drilling cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Move(Motion),
    /// G73, G81, G82, G83, G85, G89 (the number times 10).
    Cycle(u16),
}

/// Non-modal codes (group 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonModal {
    Dwell,
    /// G10 L2 / L20.
    SetOffset,
    /// G28 / G30: go home (index 0 or 1).
    Home(usize),
    /// G28.1 / G30.1: store the home.
    SetHome(usize),
    Machine,
    /// G92, G92.1, G92.2, G92.3.
    Offset(u16),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    Xy,
    Xz,
    Yz,
}

/// Letters that carry a value, in the order of `Sorted::values`.
pub const VALUE_LETTERS: &[u8] = b"XYZIJKRFSTPQLHD";

pub fn value_index(letter: u8) -> Option<usize> {
    VALUE_LETTERS.iter().position(|&c| c == letter)
}

/// One line's words by group.
#[derive(Debug, Clone, Default)]
pub struct Sorted {
    pub motion: Option<(Mode, Word)>,
    /// G80.
    pub cancel_motion: Option<Word>,
    pub non_modal: Option<(NonModal, Word)>,
    pub plane: Option<Plane>,
    /// Millimetres per unit.
    pub units: Option<f64>,
    /// Incremental.
    pub distance: Option<bool>,
    /// Incremental arc centres (G91.1; G90.1 makes them absolute).
    pub arc_incremental: Option<bool>,
    /// Work coordinate system 0..9 (G54 = 0, …, G59.3 = 8).
    pub coordinate_system: Option<usize>,
    /// Retract to the initial level (G98) or to R (G99).
    pub retract_initial: Option<bool>,
    /// Spindle M3/M4 (on) or M5 (off).
    pub spindle_on: Option<bool>,
    pub change: Option<Word>,
    /// M2 / M30.
    pub end: bool,
    /// X Y Z I J K R F S T P Q L H D, as `VALUE_LETTERS`.
    pub values: [Option<Word>; 15],
}

impl Sorted {
    pub fn value(&self, letter: u8) -> Option<Word> {
        value_index(letter).and_then(|k| self.values[k])
    }

    pub fn has_axes(&self) -> bool {
        self.values[..3].iter().any(Option::is_some)
    }
}

fn unsupported_code(w: &Word, why: &str) -> Problem {
    let msg = if why.is_empty() {
        "`{word}` is not supported".to_string()
    } else {
        format!("`{{word}}` ({why}) is not supported")
    };
    Problem::unsupported(w.span(), msg).with_help(SUPPORTED)
}

/// Sort a line's words, refusing what does not belong.
pub fn sort(words: &[Word], line: &str) -> Result<Sorted, Problem> {
    let mut sorter = Sorter {
        s: Sorted::default(),
        group_words: [None; 12],
        spindle_word: None,
        line,
    };
    for w in words {
        if w.refused() {
            return Err(
                Problem::unsupported(w.span(), refusal(w.letter).into()).with_help(SUPPORTED)
            );
        }
        match w.letter {
            b'G' => sorter.g_word(w)?,
            b'M' => sorter.m_word(w)?,
            b'N' => {}
            letter => sorter.value_word(letter, w)?,
        }
    }
    Ok(sorter.s)
}

/// A line's words sorted so far.
struct Sorter<'a> {
    s: Sorted,
    /// Which word set each group, to name both when two contradict.
    group_words: [Option<Word>; 12],
    spindle_word: Option<Word>,
    line: &'a str,
}

impl Sorter<'_> {
    /// Modal group `group` set by `w`: refused when another word of the line set it.
    fn set(&mut self, group: usize, w: &Word) -> Result<(), Problem> {
        if let Some(prev) = self.group_words[group] {
            let prev_text = self.line.get(prev.start..prev.end).unwrap_or("").trim();
            return Err(Problem::syntax(
                w.span(),
                format!("`{{word}}` and `{prev_text}` on one line contradict each other"),
                "second word of the same group",
            ));
        }
        self.group_words[group] = Some(*w);
        Ok(())
    }

    /// A G word: its modal group and what it sets.
    fn g_word(&mut self, w: &Word) -> Result<(), Problem> {
        let tenths = w.value * 10.0;
        let code = tenths.round();
        if (tenths - code).abs() > 1e-6 || !(0.0..=9999.0).contains(&code) {
            return Err(unsupported_code(w, ""));
        }
        let code = code as u16;
        match code {
            0 | 10 | 20 | 30 => {
                self.set(1, w)?;
                let m = match code {
                    0 => Motion::Rapid,
                    10 => Motion::Linear,
                    20 => Motion::Cw,
                    _ => Motion::Ccw,
                };
                self.s.motion = Some((Mode::Move(m), *w));
            }
            730 | 810 | 820 | 830 | 850 | 890 => {
                self.set(1, w)?;
                self.s.motion = Some((Mode::Cycle(code), *w));
            }
            800 => {
                self.set(1, w)?;
                self.s.cancel_motion = Some(*w);
            }
            40 | 100 | 280 | 281 | 300 | 301 | 530 | 920 | 921 | 922 | 923 => {
                self.set(0, w)?;
                self.s.non_modal = Some((
                    match code {
                        40 => NonModal::Dwell,
                        100 => NonModal::SetOffset,
                        280 => NonModal::Home(0),
                        300 => NonModal::Home(1),
                        281 => NonModal::SetHome(0),
                        301 => NonModal::SetHome(1),
                        530 => NonModal::Machine,
                        c => NonModal::Offset(c),
                    },
                    *w,
                ));
            }
            170 | 180 | 190 => {
                self.set(2, w)?;
                self.s.plane = Some(match code {
                    170 => Plane::Xy,
                    180 => Plane::Xz,
                    _ => Plane::Yz,
                });
            }
            200 | 210 => {
                self.set(3, w)?;
                self.s.units = Some(if code == 200 { 25.4 } else { 1.0 });
            }
            900 | 910 => {
                self.set(4, w)?;
                self.s.distance = Some(code == 910);
            }
            901 | 911 => {
                self.set(5, w)?;
                self.s.arc_incremental = Some(code == 911);
            }
            540..=593 if code % 10 == 0 || code > 590 => {
                self.set(6, w)?;
                self.s.coordinate_system = Some(if code > 590 {
                    (code - 591 + 6) as usize
                } else {
                    ((code - 540) / 10) as usize
                });
            }
            980 | 990 => {
                self.set(7, w)?;
                self.s.retract_initial = Some(code == 980);
            }
            // Tool length offsets: the tip is where the program says (see the docs).
            430 | 431 | 490 => self.set(8, w)?,
            // Path control: exact stop or blending, nothing to simulate.
            610 | 611 | 640 => self.set(9, w)?,
            // Feed per minute; cutter compensation off.
            940 => self.set(10, w)?,
            400 => self.set(11, w)?,
            c => return Err(unsupported_code(w, g_refusal(c))),
        }
        Ok(())
    }

    /// An M word: program end, pauses, the spindle, the tool change, coolant.
    fn m_word(&mut self, w: &Word) -> Result<(), Problem> {
        if w.value.fract() != 0.0 || w.value < 0.0 {
            return Err(unsupported_code(w, ""));
        }
        match w.value as i64 {
            2 | 30 => self.s.end = true,
            // Pauses: a simulation does not stop.
            0 | 1 | 60 => {}
            3..=5 => {
                if let Some(prev) = self.spindle_word {
                    let prev_text = self.line.get(prev.start..prev.end).unwrap_or("").trim();
                    return Err(Problem::syntax(
                        w.span(),
                        format!("`{{word}}` and `{prev_text}` on one line contradict each other"),
                        "second spindle word",
                    ));
                }
                self.spindle_word = Some(*w);
                self.s.spindle_on = Some(w.value != 5.0);
            }
            6 => self.s.change = Some(*w),
            7..=9 => {}
            c => {
                let why = match c {
                    48..=53 => "override control",
                    61 => "set current tool",
                    62..=68 => "digital and analog outputs",
                    98 | 99 => "subprogram call",
                    100..=199 => "user-defined M code",
                    _ => "",
                };
                return Err(unsupported_code(w, why));
            }
        }
        Ok(())
    }

    /// A value word (X Y Z I J K R F S T P Q L H D), once a line.
    fn value_word(&mut self, letter: u8, w: &Word) -> Result<(), Problem> {
        let Some(k) = value_index(letter) else {
            return Err(Problem::unsupported(w.span(), refusal(letter).into()).with_help(SUPPORTED));
        };
        if self.s.values[k].is_some() {
            return Err(Problem::syntax(
                w.span(),
                format!("`{}` appears twice on one line", letter as char),
                "second one",
            ));
        }
        self.s.values[k] = Some(*w);
        Ok(())
    }
}

/// Why a G code the native reader lacks is refused (`code` is the number times 10).
fn g_refusal(code: u16) -> &'static str {
    match code {
        410..=429 => "cutter radius compensation",
        380..=389 => "probing",
        330..=339 | 760 | 761 | 840..=849 | 860..=889 => "a cycle the native reader lacks",
        930 => "inverse time feed",
        950 => "feed per revolution",
        960 | 970 => "spindle speed mode",
        50..=59 | 70..=79 | 80..=89 => "a lathe or spline mode",
        _ => "",
    }
}
