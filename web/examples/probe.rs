fn main() {
    let t = std::time::Instant::now();
    let v = spanwind_web::lessons::flutter(&Default::default()).unwrap();
    println!("flutter {:?} pk {} sp {} selberg {}", t.elapsed(), v["pk"], v["spectral_peak"], v["selberg_m_s"]);
    println!("{}", v["report"]);
    let t = std::time::Instant::now();
    let v = spanwind_web::lessons::buffeting(&Default::default()).unwrap();
    println!("buffeting {:?} rms {} unity {} n {}", t.elapsed(), v["rms"], v["rms_unity"], v["grid_hz"].as_array().unwrap().len());
    let t = std::time::Instant::now();
    let v = spanwind_web::lessons::record(&spanwind_web::lessons::RecordParams{span: spanwind_web::cases::SpanParams{lateral_mode:false, ..Default::default()}, seed: 1, record_s: 600.0}).unwrap();
    println!("record {:?} startup {}", t.elapsed(), v["start_up_s"]);
    let t = std::time::Instant::now();
    let _ = spanwind_web::lessons::vortex(&spanwind_web::lessons::VortexParams{iu:0.0, damping:[0.0014,0.0018]}).unwrap();
    println!("vortex {:?}", t.elapsed());
    for sim in ["state_space", "rapier"] {
    let t = std::time::Instant::now();
    let v = spanwind_web::lessons::identify(&spanwind_web::lessons::IdentifyParams{speed_m_s:4.0, snr_db:Some(30.0), seed:1, record_s:8.0, simulator: sim.into()}).unwrap();
    println!("identify {sim} {:?} {} {}", t.elapsed(), v["identified"], v["truth"]);
    }
}
