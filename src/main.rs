//! `oosim`: the command-line program.
fn main() {
    println!("oosim {}", env!("CARGO_PKG_VERSION"));
}
