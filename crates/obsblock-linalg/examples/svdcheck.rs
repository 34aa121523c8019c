use nalgebra::DMatrix;
use obsblock_linalg::{Backend, C64, Nalgebra};
fn main() {
    let r = [2.022e-2, -2.737e-2, -2.639e-2, -6.455e-4, -2.127e-2, 2.879e-2, 2.777e-2, 6.791e-4];
    let a = DMatrix::from_row_slice(2, 4, &r).map(|x| C64::new(x, 0.0));
    let s = Nalgebra.svd_complex(&a).unwrap();
    println!("s = {}", s.s);
    println!("v = {}", s.v);
    println!("a v = {}", &a * &s.v);
    let s2 = Nalgebra.svd(&a.map(|z| z.re)).unwrap();
    println!("real s = {} v = {}", s2.s, s2.v);
}
