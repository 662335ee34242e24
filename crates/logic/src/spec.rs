//! A GR(1) specification with every section of slugsin, structuredslugs and
//! env_repair's structuredslugsplus. Each formula keeps where it came from.

use crate::formula::Formula;
use crate::vars::{VarKind, VarTable};
use std::fmt;

/// The formula sections. Variable declarations live in the [`VarTable`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Section {
    /// `[ENV_INIT]`: the environment's initial states.
    EnvInit,
    /// `[SYS_INIT]`: the system's initial states.
    SysInit,
    /// `[ENV_TRANS]`: the environment's safety assumptions.
    EnvTrans,
    /// `[ENV_TRANS_HARD]`: environment assumptions repair must keep.
    EnvTransHard,
    /// `[SYS_TRANS]`: the system's safety guarantees.
    SysTrans,
    /// `[SYS_TRANS_HARD]`: system guarantees repair must keep.
    SysTransHard,
    /// `[ENV_LIVENESS]`: what the environment does infinitely often.
    EnvLiveness,
    /// `[SYS_LIVENESS]`: the system's goals, reached infinitely often.
    SysLiveness,
    /// `[CHANGE_CONS]`: how a skill's effects may change inputs (repair).
    ChangeCons,
    /// `[NOT_ALLOWED_REPAIR]`: changes repair may not make.
    NotAllowedRepair,
    /// `[CHANGE_REPAIR_CONS]`: constraints on repaired changes.
    ChangeRepairCons,
}

impl Section {
    /// Every section, in the order the writers emit them.
    pub const ALL: [Section; 11] = [
        Section::EnvInit,
        Section::SysInit,
        Section::EnvTrans,
        Section::EnvTransHard,
        Section::SysTrans,
        Section::SysTransHard,
        Section::EnvLiveness,
        Section::SysLiveness,
        Section::ChangeCons,
        Section::NotAllowedRepair,
        Section::ChangeRepairCons,
    ];

    /// The sections Slugs itself knows.
    pub const SLUGS: [Section; 6] = [
        Section::EnvInit,
        Section::SysInit,
        Section::EnvTrans,
        Section::SysTrans,
        Section::EnvLiveness,
        Section::SysLiveness,
    ];

    /// The section's header line, e.g. `[ENV_INIT]`.
    pub fn header(self) -> &'static str {
        match self {
            Section::EnvInit => "[ENV_INIT]",
            Section::SysInit => "[SYS_INIT]",
            Section::EnvTrans => "[ENV_TRANS]",
            Section::EnvTransHard => "[ENV_TRANS_HARD]",
            Section::SysTrans => "[SYS_TRANS]",
            Section::SysTransHard => "[SYS_TRANS_HARD]",
            Section::EnvLiveness => "[ENV_LIVENESS]",
            Section::SysLiveness => "[SYS_LIVENESS]",
            Section::ChangeCons => "[CHANGE_CONS]",
            Section::NotAllowedRepair => "[NOT_ALLOWED_REPAIR]",
            Section::ChangeRepairCons => "[CHANGE_REPAIR_CONS]",
        }
    }

    /// The section a header line names.
    pub fn from_header(h: &str) -> Option<Section> {
        Section::ALL.into_iter().find(|s| s.header() == h)
    }

    fn index(self) -> usize {
        Section::ALL.iter().position(|s| *s == self).unwrap_or(0)
    }

    /// Only in structuredslugsplus.
    pub fn is_plus_only(self) -> bool {
        !Section::SLUGS.contains(&self)
    }

    /// Highest number of primes allowed on a variable of `kind` here, or
    /// `None` if the kind may not appear at all (Slugs' per-section rules;
    /// repair sections may look one step further on inputs).
    pub fn max_primes(self, kind: VarKind) -> Option<u8> {
        use Section::*;
        match (self, kind) {
            (EnvInit, VarKind::Input) => Some(0),
            (EnvInit, VarKind::Output) => None,
            (SysInit, _) => Some(0),
            (EnvTrans | EnvTransHard, VarKind::Input) => Some(1),
            (EnvTrans | EnvTransHard, VarKind::Output) => Some(0),
            (SysTrans | SysTransHard | EnvLiveness | SysLiveness, _) => Some(1),
            (ChangeCons | NotAllowedRepair | ChangeRepairCons, VarKind::Input) => Some(2),
            (ChangeCons | NotAllowedRepair | ChangeRepairCons, VarKind::Output) => Some(1),
        }
    }

    /// What may appear here, in words, for error messages.
    pub fn allowed_description(self) -> &'static str {
        use Section::*;
        match self {
            EnvInit => "only unprimed inputs",
            SysInit => "unprimed inputs and outputs",
            EnvTrans | EnvTransHard => "inputs, outputs and primed inputs (no primed outputs)",
            SysTrans | SysTransHard | EnvLiveness | SysLiveness => "inputs and outputs, primed or not",
            ChangeCons | NotAllowedRepair | ChangeRepairCons => "inputs up to x'' and outputs up to y'",
        }
    }
}

impl fmt::Display for Section {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.header())
    }
}

/// Where a formula came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Written in a file.
    Source {
        /// The 1-based line.
        line: u32,
        /// The line's text, trimmed.
        text: String,
    },
    /// The range constraint of a non-power-of-two integer variable, added as
    /// Slugs' compiler adds it (not printed back to structured formats,
    /// where parsing adds it again).
    RangeLimit {
        /// The integer variable.
        name: String,
        /// Whether it limits the next value (in a transition section)
        /// rather than the current one (in an initial section).
        primed: bool,
    },
    /// Built by a program (relaxation, repair, generation), with a reason.
    Generated(String),
}

#[derive(Clone, Debug, PartialEq, Eq)]
/// A formula of a section and where it came from.
pub struct SpecFormula {
    /// The formula.
    pub formula: Formula,
    /// Where it came from.
    pub origin: Origin,
}

impl SpecFormula {
    /// The source line, when it was read from a file.
    pub fn line(&self) -> Option<u32> {
        match &self.origin {
            Origin::Source { line, .. } => Some(*line),
            _ => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
/// One line of a section: a formula or a comment.
pub enum Entry {
    /// A `#` comment line, kept so conversions keep the author's notes.
    Comment(String),
    /// A formula.
    Formula(SpecFormula),
}

impl Entry {
    /// The formula, when this entry is one (not a comment).
    pub fn formula(&self) -> Option<&SpecFormula> {
        match self {
            Entry::Formula(f) => Some(f),
            Entry::Comment(_) => None,
        }
    }
}

/// The input formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Slugs' native prefix format, `.slugsin`.
    Slugsin,
    /// Slugs' infix input format with integers, `.structuredslugs`.
    StructuredSlugs,
    /// env_repair's format with the repair sections, `.structuredslugsplus`.
    StructuredSlugsPlus,
}

impl Format {
    /// The format a file's extension names.
    pub fn from_extension(path: &std::path::Path) -> Option<Format> {
        match path.extension()?.to_str()? {
            "slugsin" => Some(Format::Slugsin),
            "structuredslugs" => Some(Format::StructuredSlugs),
            "structuredslugsplus" => Some(Format::StructuredSlugsPlus),
            _ => None,
        }
    }

    /// The format with this [`Format::name`].
    pub fn from_name(name: &str) -> Option<Format> {
        match name {
            "slugsin" => Some(Format::Slugsin),
            "structuredslugs" => Some(Format::StructuredSlugs),
            "structuredslugsplus" => Some(Format::StructuredSlugsPlus),
            _ => None,
        }
    }

    /// The format's name, as command lines spell it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Slugsin => "slugsin",
            Format::StructuredSlugs => "structuredslugs",
            Format::StructuredSlugsPlus => "structuredslugsplus",
        }
    }

    /// The file extension, without the dot (the same as the name).
    pub fn extension(self) -> &'static str {
        self.name()
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
/// A GR(1) specification: the variables and every section's entries.
pub struct Spec {
    /// The declared variables.
    pub vars: VarTable,
    sections: Vec<Vec<Entry>>,
    /// The format this spec was read from.
    pub format: Format,
}

impl Spec {
    /// An empty spec over `vars`.
    pub fn new(vars: VarTable, format: Format) -> Self {
        Spec { vars, sections: vec![Vec::new(); Section::ALL.len()], format }
    }

    /// Every entry of a section, comments included, in file order.
    pub fn entries(&self, s: Section) -> &[Entry] {
        &self.sections[s.index()]
    }

    /// The entries of a section, to edit.
    pub fn entries_mut(&mut self, s: Section) -> &mut Vec<Entry> {
        &mut self.sections[s.index()]
    }

    /// The formulas of a section, in file order.
    pub fn formulas(&self, s: Section) -> impl Iterator<Item = &SpecFormula> {
        self.sections[s.index()].iter().filter_map(Entry::formula)
    }

    /// Number of formulas in a section.
    pub fn count(&self, s: Section) -> usize {
        self.formulas(s).count()
    }

    /// Appends a formula to a section.
    pub fn push(&mut self, s: Section, formula: Formula, origin: Origin) {
        self.sections[s.index()].push(Entry::Formula(SpecFormula { formula, origin }));
    }

    /// Appends a comment line to a section. Control characters become
    /// spaces, so the comment stays one line when written (a newline
    /// would let the text after it be read as the spec's own).
    pub fn push_comment(&mut self, s: Section, text: impl Into<String>) {
        let text: String = text.into().chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
        self.sections[s.index()].push(Entry::Comment(text));
    }

    /// The formulas Slugs would see in one of its six sections: the plus
    /// format's hard sections are conjoined into the transition sections,
    /// repair metadata is dropped.
    pub fn slugs_view(&self, s: Section) -> Vec<&SpecFormula> {
        self.slugs_entries(s).into_iter().filter_map(Entry::formula).collect()
    }

    /// [`Spec::slugs_view`] with the comments kept: the entries the slugsin
    /// writer puts in one of Slugs' six sections.
    pub fn slugs_entries(&self, s: Section) -> Vec<&Entry> {
        let mut out: Vec<&Entry> = self.entries(s).iter().collect();
        match s {
            Section::EnvTrans => out.extend(self.entries(Section::EnvTransHard)),
            Section::SysTrans => out.extend(self.entries(Section::SysTransHard)),
            _ => {}
        }
        out
    }

    /// Whether anything beyond Slugs' six sections is used.
    pub fn uses_plus_sections(&self) -> bool {
        Section::ALL.iter().any(|s| s.is_plus_only() && !self.entries(*s).is_empty())
    }

    /// The same spec with every integer comparison replaced by its Boolean
    /// circuit (what Slugs' compiler emits).
    pub fn lowered(&self) -> Spec {
        let mut out = self.clone();
        for sec in &mut out.sections {
            for e in sec.iter_mut() {
                if let Entry::Formula(f) = e {
                    f.formula = f.formula.lower(&self.vars);
                }
            }
        }
        out
    }

    /// A one-screen description: variables and formulas per section.
    pub fn summary(&self) -> Summary {
        let inputs = self.vars.declared_count(VarKind::Input);
        let outputs = self.vars.declared_count(VarKind::Output);
        Summary {
            format: self.format,
            inputs,
            outputs,
            input_bits: self.vars.of_kind(VarKind::Input).len(),
            output_bits: self.vars.of_kind(VarKind::Output).len(),
            ints: self.vars.num_ints(),
            sections: Section::ALL.iter().map(|s| (*s, self.count(*s))).collect(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
/// The counts [`Spec::summary`] reports.
pub struct Summary {
    /// The format the spec was read from.
    pub format: Format,
    /// Declared inputs (an integer counts once).
    pub inputs: usize,
    /// Declared outputs (an integer counts once).
    pub outputs: usize,
    /// Boolean input variables, integer bits included.
    pub input_bits: usize,
    /// Boolean output variables, integer bits included.
    pub output_bits: usize,
    /// Integer variables.
    pub ints: usize,
    /// Formulas per section, every section listed.
    pub sections: Vec<(Section, usize)>,
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "format: {}", self.format.name())?;
        let bits = |n: usize, b: usize| {
            if n == b {
                String::new()
            } else {
                format!(" ({b} bits)")
            }
        };
        writeln!(f, "inputs: {}{}", self.inputs, bits(self.inputs, self.input_bits))?;
        writeln!(f, "outputs: {}{}", self.outputs, bits(self.outputs, self.output_bits))?;
        if self.ints > 0 {
            writeln!(f, "integer variables: {}", self.ints)?;
        }
        writeln!(f, "formulas per section:")?;
        for (s, n) in &self.sections {
            if *n > 0 || !s.is_plus_only() || self.format == Format::StructuredSlugsPlus {
                writeln!(f, "  {:<22}{n}", s.header())?;
            }
        }
        Ok(())
    }
}
