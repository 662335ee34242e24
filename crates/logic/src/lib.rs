//! mend-logic: formulas, specs, and the Slugs input formats.
