//! Skill repair (Section IV-C of the paper).
