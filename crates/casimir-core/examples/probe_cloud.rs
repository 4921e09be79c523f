use casimir_core::custom::*;
use casimir_core::custom_cloud::*;
use std::sync::Arc;
fn main() {
    let p = Preset::named("maxwell-bloch").unwrap();
    let s = Arc::new(p.spec().compile(1.0).unwrap());
    let h = s.energy(&p.x0);
    let t: Vec<_> = s
        .equilibria(h, view_radius(&p.x0))
        .iter()
        .filter(|e| e.stability == Stability::Asymptotic)
        .map(|e| e.x)
        .collect();
    let mut c = CustomCloud::new(s.clone(), &p.x0, 0.3, 5, &t, view_radius(&p.x0));
    println!("cost {} targets {t:?}", c.cost_per_sample());
    for _ in 0..12 {
        c.advance(1);
        println!("{:?}", c.x[0]);
    }
}
