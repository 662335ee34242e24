//! A GR(1) specification with every section of slugsin, structuredslugs and
//! env_repair's structuredslugsplus. Each formula keeps where it came from.

use crate::formula::Formula;
use crate::vars::{VarKind, VarTable};
use std::fmt;

/// The formula sections. Variable declarations live in the [`VarTable`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Section {
    EnvInit,
    SysInit,
    EnvTrans,
    EnvTransHard,
    SysTrans,
    SysTransHard,
    EnvLiveness,
    SysLiveness,
    ChangeCons,
    NotAllowedRepair,
    ChangeRepairCons,
}

impl Section {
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
    /// Written in a file: 1-based line and the line's text.
    Source { line: u32, text: String },
    /// The range constraint of a non-power-of-two integer variable, added as
    /// Slugs' compiler adds it (not printed back to structured formats,
    /// where parsing adds it again).
    RangeLimit { name: String, primed: bool },
    /// Built by a program (relaxation, repair, generation), with a reason.
    Generated(String),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecFormula {
    pub formula: Formula,
    pub origin: Origin,
}

impl SpecFormula {
    pub fn line(&self) -> Option<u32> {
        match &self.origin {
            Origin::Source { line, .. } => Some(*line),
            _ => None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Entry {
    /// A `#` comment line, kept so conversions keep the author's notes.
    Comment(String),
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
    Slugsin,
    StructuredSlugs,
    StructuredSlugsPlus,
}

impl Format {
    pub fn from_extension(path: &std::path::Path) -> Option<Format> {
        match path.extension()?.to_str()? {
            "slugsin" => Some(Format::Slugsin),
            "structuredslugs" => Some(Format::StructuredSlugs),
            "structuredslugsplus" => Some(Format::StructuredSlugsPlus),
            _ => None,
        }
    }

    pub fn from_name(name: &str) -> Option<Format> {
        match name {
            "slugsin" => Some(Format::Slugsin),
            "structuredslugs" => Some(Format::StructuredSlugs),
            "structuredslugsplus" => Some(Format::StructuredSlugsPlus),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Format::Slugsin => "slugsin",
            Format::StructuredSlugs => "structuredslugs",
            Format::StructuredSlugsPlus => "structuredslugsplus",
        }
    }

    pub fn extension(self) -> &'static str {
        self.name()
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Spec {
    pub vars: VarTable,
    sections: Vec<Vec<Entry>>,
    /// The format this spec was read from.
    pub format: Format,
}

impl Spec {
    pub fn new(vars: VarTable, format: Format) -> Self {
        Spec { vars, sections: vec![Vec::new(); Section::ALL.len()], format }
    }

    pub fn entries(&self, s: Section) -> &[Entry] {
        &self.sections[s.index()]
    }

    pub fn entries_mut(&mut self, s: Section) -> &mut Vec<Entry> {
        &mut self.sections[s.index()]
    }

    pub fn formulas(&self, s: Section) -> impl Iterator<Item = &SpecFormula> {
        self.sections[s.index()].iter().filter_map(Entry::formula)
    }

    pub fn count(&self, s: Section) -> usize {
        self.formulas(s).count()
    }

    pub fn push(&mut self, s: Section, formula: Formula, origin: Origin) {
        self.sections[s.index()].push(Entry::Formula(SpecFormula { formula, origin }));
    }

    pub fn push_comment(&mut self, s: Section, text: impl Into<String>) {
        self.sections[s.index()].push(Entry::Comment(text.into()));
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
pub struct Summary {
    pub format: Format,
    pub inputs: usize,
    pub outputs: usize,
    pub input_bits: usize,
    pub output_bits: usize,
    pub ints: usize,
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
