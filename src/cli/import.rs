//! `granlat import`: the data researchers bring, to a trajectory/ folder.

use granlat::import::particles;
use granlat::lattice::Boundary;
use std::path::PathBuf;

/// Arguments of `granlat import particles`.
#[derive(Debug, clap::Args)]
pub struct ParticleArgs {
    /// A CSV table of particle tracks with the columns frame, particle, x, y (in any order;
    /// others ignored), as trackpy's linked DataFrame.to_csv() writes it.
    pub table: PathBuf,
    /// The frames' rate in Hz, 1e-6 ..= 1e6 (a table names none).
    #[arg(long, value_parser = super::strobe_hz)]
    pub sample_hz: f64,
    /// Boundary of the pattern: free (a block cut out of a larger pattern), fixed, or
    /// periodic (the tracks cover a whole torus; unwrapped positions).
    #[arg(long, default_value = "free", value_parser = clap::value_parser!(Boundary))]
    pub boundary: Boundary,
    /// The trajectory folder to write [default: trajectory/ beside the table].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The importers.
#[derive(Debug, clap::Subcommand)]
pub enum Which {
    /// Particle tracks (frame, particle, x, y) to a lattice trajectory: the sites are the
    /// time-averaged positions on the lattice index, a track lost and born again joins its
    /// site, a site missing from a frame holds its last position (counted), the uniform
    /// translation is removed and reported.
    Particles(ParticleArgs),
}

/// Arguments of `granlat import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to import.
    #[command(subcommand)]
    pub which: Which,
}

/// Run `granlat import`.
pub fn run(args: &Args) -> Result<(), String> {
    let Which::Particles(a) = &args.which;
    let text = std::fs::read_to_string(&a.table).map_err(|e| {
        format!(
            "{}: {e}: give the CSV table of particle tracks",
            a.table.display()
        )
    })?;
    let here = |p: Option<&std::path::Path>| {
        p.filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."))
            .to_path_buf()
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| here(a.table.parent()).join("trajectory"));
    let parent = here(out.parent());
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "trajectory".into());
    super::claim(&parent, &[name.as_str()], "import", &a.table)?;
    let in_table = |e: particles::ImportError| format!("{}: {e}", a.table.display());
    let rows = particles::parse_csv(&text).map_err(in_table)?;
    let imp = particles::from_rows(&rows, a.sample_hz, a.boundary).map_err(in_table)?;
    imp.trajectory.write(&out).map_err(|e| e.to_string())?;
    let t = &imp.trajectory;
    println!(
        "{} x {} {} lattice, {} frames at {} Hz from {} particles ({} joined a site as a re-born track), a = {} in the table's unit; {} site-frames missing ({:.2} %, held at their last position); uniform translation rms {} a removed -> {}",
        t.size,
        t.size,
        t.boundary,
        t.samples(),
        t.sample_hz,
        imp.particles,
        imp.merged,
        granlat::io::sig(imp.spacing, 5),
        imp.missing_site_frames,
        100.0 * imp.missing_site_frames as f64 / (t.samples() * t.sites_count()).max(1) as f64,
        granlat::io::sig(imp.translation_rms_a, 3),
        out.display()
    );
    Ok(())
}
