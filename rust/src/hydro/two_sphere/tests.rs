use super::*;

#[test]
fn quick_print() {
    for s in [2.001, 2.01, 2.1, 2.5, 3.0, 4.0, 10.0] {
        println!("{s} {:?}", pair_scalars(s).to_array());
    }
}
