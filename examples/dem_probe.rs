//! Scratch viewer: render a height-map frame and its structure factor to PNG.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let frames = granlat::imaging::read_stack(std::path::Path::new(&args[1])).unwrap();
    let last = frames.last().unwrap();
    let png = granlat::plot::pattern::render_map(
        last,
        last.width as f64,
        "x (px)",
        "y (px)",
        "frame",
        false,
    )
    .unwrap();
    std::fs::write(&args[2], png).unwrap();
    let s = granlat::dem::camera::structure_factor(&frames);
    let (l, _) = granlat::dem::camera::wavelength(
        &s,
        last.width,
        last.height,
        last.width as f64,
        last.height as f64,
    );
    println!("{} frames, wavelength {l:.2} px", frames.len());
}
