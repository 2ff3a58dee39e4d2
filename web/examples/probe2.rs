fn main() {
    for aero in ["box_girder", "flat_plate"] {
        let p: spanwind_web::cases::SectionParams = serde_json::from_str(&format!(r#"{{"width_m":31,"mass_kg_m":22740,"inertia_kg_m2_m":2470000,"heave_hz":0.1,"torsion_hz":0.278,"damping_ratio":0.003,"aero":"{aero}","speed_max_m_s":100}}"#)).unwrap();
        let case = spanwind_web::cases::section_case(&p).unwrap().load().unwrap();
        let t = std::time::Instant::now();
        let opt = spanwind::freq::sweep::SweepOptions { spectral_peak: false, pk_step_m_s: std::env::var("STEP").unwrap().parse().unwrap(), ..Default::default() };
        let (pk, fl) = spanwind::freq::sweep::flutter(&case, &opt, |_, _, _| ());
        println!("{aero} pk: {:?} onset {:?} ended {:?} calls {:?}", t.elapsed(), fl.speed_m_s, pk.branch_ended_m_s, 0);
        let t = std::time::Instant::now();
        let opt = spanwind::freq::sweep::SweepOptions { spectral_peak: true, ..Default::default() };
        let _ = spanwind::freq::sweep::flutter(&case, &opt, |_, _, _| ());
        println!("{aero} both: {:?}", t.elapsed());
    }
}
#[allow(dead_code)]
fn x() {}
