//! What a user can do about a refused input, named by what it does and not by any front
//! end's spelling of it. A library error says what is wrong (its `Display`) and, through
//! [`Remedied::remedy`], which remedy applies; the command line then says it with its
//! flags (`give --out a new folder, or --overwrite to replace it`) and the Python package
//! with its keywords (`give out= a new folder, or overwrite=True to replace it`), so
//! neither reads the other's words.

/// A remedy a front end spells in its own words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Remedy {
    /// Write into another output folder, or replace the entry that is there.
    NewOutputOrOverwrite,
    /// Give the job an output folder of its own (not inside another job's output).
    OwnOutput,
    /// Name a folder as the output (the path given is a file).
    OutputFolder,
    /// An interrupted run can be continued: continue it from its checkpoint, end it
    /// there (where the front end can), or start again, replacing it.
    ContinueEndOrRestart,
    /// Continue the stopped run from its last checkpoint.
    Continue,
    /// There is no interrupted run to continue or end: run without asking to.
    StartAfresh,
    /// The checkpoint is of another scene or damaged: delete it and start afresh.
    DeleteAndStartAfresh,
    /// Track the frames with a free boundary (the largest block of sites they show).
    FreeBoundary,
    /// Map this role (x, y, id, …) to the table's column of another name.
    MapColumn(String),
    /// Name the dump's radius column.
    RadiusColumn,
}

/// How a front end says a library error's remedies and option names.
#[derive(Debug, Clone, Copy)]
pub struct Words {
    /// A remedy in the front end's words.
    pub remedy: fn(&Remedy) -> String,
    /// An option of a job, named in the library as Python spells its keyword
    /// (`pixels_per_diameter`), in the front end's spelling (`--pixels-per-diameter`).
    pub option: fn(&str) -> String,
}

/// An error that may come with a [`Remedy`], or name options of the job that refused.
pub trait Remedied: std::fmt::Display {
    /// The remedy, if the error has one.
    fn remedy(&self) -> Option<Remedy> {
        None
    }

    /// The options the message names, as the library spells them (snake_case).
    fn options(&self) -> Vec<&'static str> {
        Vec::new()
    }

    /// The error in a front end's words: its options spelled by `words.option`, then
    /// `": {remedy}"` if it has one.
    fn said(&self, words: &Words) -> String {
        plainly(self, words)
    }
}

/// [`Remedied::said`]'s default, for the errors that override it to fall back on.
pub fn plainly<E: Remedied + ?Sized>(e: &E, words: &Words) -> String {
    let mut text = e.to_string();
    for o in e.options() {
        text = spelled(&text, o, &(words.option)(o));
    }
    match e.remedy() {
        Some(r) => format!("{text}: {}", (words.remedy)(&r)),
        None => text,
    }
}

/// `text` with every whole-word `name` (not inside a longer identifier) replaced by
/// `by`.
pub fn spelled(text: &str, name: &str, by: &str) -> String {
    let ident = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(name) {
        let before = if i > 0 {
            rest[..i].chars().last()
        } else {
            out.chars().last()
        };
        let after = rest[i + name.len()..].chars().next();
        out.push_str(&rest[..i]);
        out.push_str(if ident(before) || ident(after) {
            name
        } else {
            by
        });
        rest = &rest[i + name.len()..];
    }
    out + rest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only whole words are respelled; the remedy follows the message.
    #[test]
    fn options_are_respelled_as_whole_words() {
        assert_eq!(
            spelled(
                "rate_min 3 and rate_max 2; my_rate_min",
                "rate_min",
                "--rate-min"
            ),
            "--rate-min 3 and rate_max 2; my_rate_min"
        );
        assert_eq!(spelled("x rate_min", "rate_min", "R"), "x R");
    }
}
