//! mend-bdd: a small BDD trait and its backends (oxidd, biodivine-lib-bdd).
