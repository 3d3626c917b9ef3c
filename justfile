# Everyday recipes; each is a plain cargo call (just is optional: `cargo install just`).

# List the recipes.
default:
    @just --list

# The test suite (the README's test command).
test:
    cargo test --workspace

# Format and lint as CI does.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# Format the code.
fmt:
    cargo fmt --all

# What CI runs.
ci:
    bash .ci/run

# Run one scenario: `just run scenarios/paper/fig05_06_trapezoid.toml out/fig05`.
run scenario out="out":
    cargo run --release -- run {{scenario}} --out {{out}}

# Reproduce the paper: every scenario under scenarios/paper, report in report/.
paper:
    cargo run --release -- paper

# Benchmarks (criterion).
bench:
    cargo bench --workspace

# The integrator's known-answer examples.
examples:
    cargo run --release -p oosim-hybrid --example thermostat
    cargo run --release -p oosim-hybrid --example bouncing_ball
    cargo run --release -p oosim-hybrid --example sliding_block
    cargo run --release -p oosim-hybrid --example oscillator_crossings

# Fuzz the scenario loader (cargo install cargo-fuzz; stable works with RUSTC_BOOTSTRAP=1; see fuzz/README.md).
fuzz seconds="60":
    cd fuzz && RUSTC_BOOTSTRAP=1 cargo fuzz run scenario_loader -- -max_total_time={{seconds}} -dict=scenario.dict -max_len=4096 -timeout=10

# Run a sweep: `just sweep scenarios/sweeps/robustness_mc.toml out/mc`.
sweep file out="out/sweep":
    cargo run --release -- sweep {{file}} --out {{out}}

# API docs, warnings as errors.
doc:
    RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps
