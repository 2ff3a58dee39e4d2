fn main() {
    let p = spanwind_web::lessons::RecordParams{span: spanwind_web::cases::SpanParams{lateral_mode:false, ..Default::default()}, seed: 1, record_s: 600.0};
    let t = std::time::Instant::now();
    let _ = spanwind_web::lessons::record(&p).unwrap();
    println!("record {:?}", t.elapsed());
}
