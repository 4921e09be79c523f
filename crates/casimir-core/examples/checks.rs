//! Prints the paper checks (the same as `casimir check`, without the app).
fn main() {
    for c in casimir_core::checks::paper_checks() {
        println!("{:7} {} — {}", c.status.to_string(), c.claim, c.figure);
    }
}
