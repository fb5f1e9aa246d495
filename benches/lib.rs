//! Nothing: the package holds the workspace's criterion benches (`cargo bench --bench NAME`),
//! each a file of its own beside this one.
