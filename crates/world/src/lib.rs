//! mend-world: the robot abstraction.
//!
//! Will own regions (boxes), objects, user inputs and skills; generating a
//! structuredslugsplus spec from them (propositions, mutual exclusion, frame
//! axioms, skill encodings); grounding and inverse grounding between poses
//! and input states; and importing env_repair's `files.json` input folders.
//! Nothing is implemented yet: see the abstraction issue.
