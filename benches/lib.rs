//! The criterion benchmarks of `cirl` (`cargo bench -p cirl-bench --bench NAME`). This
//! package holds no code of its own: its benches are `solver`, `plans`, `online`, `env`
//! and `binding_reference`, and `docs/performance.md` gives their figures.
