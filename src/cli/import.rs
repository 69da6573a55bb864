//! `granlat import`: the data researchers bring, to a trajectory/ folder.

use granlat::import::{atoms, particles};
use granlat::lattice::Boundary;
use std::path::{Path, PathBuf};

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

/// Arguments of `granlat import lammps`.
#[derive(Debug, clap::Args)]
#[command(group = clap::ArgGroup::new("rate").required(true).args(["sample_hz", "timestep"]))]
pub struct LammpsArgs {
    /// A LAMMPS text dump of the lattice's atoms (`dump ID all custom N FILE id xu yu`,
    /// or `x y` with `ix iy`; `vx vy` are read where present), every N steps.
    pub dump: PathBuf,
    /// The snapshots' rate in Hz (per the run's time unit), 1e-6 ..= 1e6.
    #[arg(long, value_parser = super::strobe_hz)]
    pub sample_hz: Option<f64>,
    /// The run's timestep dt (its time unit): the rate is 1/(N dt), N the dump's stride.
    #[arg(long, value_parser = super::positive)]
    pub timestep: Option<f64>,
    /// A quantity in a column of another name, ROLE=NAME (roles id, x, y, ix, iy, vx,
    /// vy), e.g. `--column x=v_ux --column y=v_uy`; repeat for each.
    #[arg(long, value_name = "ROLE=NAME")]
    pub column: Vec<String>,
    /// Boundary of the lattice [default: the dump header's, periodic if x and y are pp,
    /// else free].
    #[arg(long, value_parser = clap::value_parser!(Boundary))]
    pub boundary: Option<Boundary>,
    /// The trajectory folder to write [default: trajectory/ beside the dump].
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
    /// A LAMMPS dump of lattice atoms to a lattice trajectory: positions unwrapped (xu yu,
    /// image flags or continuity), the sites the atoms' time-averaged positions on the
    /// lattice index, the box's periodicity from the dump header, the uniform translation
    /// removed and reported.
    Lammps(LammpsArgs),
}

/// Arguments of `granlat import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to import.
    #[command(subcommand)]
    pub which: Which,
}

/// `path`'s folder, "." for a bare name.
fn folder(p: Option<&Path>) -> PathBuf {
    p.filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// Read `input` (what it should be: `what`), claim `out` (default trajectory/ beside the
/// input) for it, before any work.
fn start(input: &Path, out: &Option<PathBuf>, what: &str) -> Result<(String, PathBuf), String> {
    let text = std::fs::read_to_string(input)
        .map_err(|e| format!("{}: {e}: give {what}", input.display()))?;
    let out = out
        .clone()
        .unwrap_or_else(|| folder(input.parent()).join("trajectory"));
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "trajectory".into());
    super::claim(&folder(out.parent()), &[name.as_str()], "import", input)?;
    Ok((text, out))
}

/// Write the record and say what the import found (`how`: the source's own words).
fn finish(imp: &particles::ParticleImport, out: &Path, how: &str) -> Result<(), String> {
    imp.trajectory.write(out).map_err(|e| e.to_string())?;
    let t = &imp.trajectory;
    println!(
        "{} x {} {} lattice, {} frames at {} Hz from {} {how} ({} joined a site as a re-born track), a = {} in the source's unit; {} site-frames missing ({:.2} %, held at their last position); uniform translation rms {} a removed -> {}",
        t.size,
        t.size,
        t.boundary,
        t.samples(),
        granlat::io::sig(t.sample_hz, 6),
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

/// Run `granlat import`.
pub fn run(args: &Args) -> Result<(), String> {
    match &args.which {
        Which::Particles(a) => {
            let (text, out) = start(&a.table, &a.out, "the CSV table of particle tracks")?;
            let in_table = |e: particles::ImportError| format!("{}: {e}", a.table.display());
            let rows = particles::parse_csv(&text).map_err(in_table)?;
            let imp = particles::from_rows(&rows, a.sample_hz, a.boundary).map_err(in_table)?;
            finish(&imp, &out, "particles")
        }
        Which::Lammps(a) => {
            let mut columns = atoms::Columns::default();
            for c in &a.column {
                let (role, name) = c
                    .split_once('=')
                    .ok_or_else(|| format!("--column {c}: give ROLE=NAME, e.g. x=v_ux"))?;
                columns
                    .set(role.trim(), name.trim())
                    .map_err(|e| format!("--column {c}: {e}"))?;
            }
            let rate = match (a.sample_hz, a.timestep) {
                (Some(f), _) => atoms::Rate::SampleHz(f),
                (None, Some(dt)) => atoms::Rate::Timestep(dt),
                (None, None) => {
                    return Err("import lammps: give --sample-hz F or --timestep DT".into())
                }
            };
            let (text, out) = start(&a.dump, &a.out, "a LAMMPS text dump of the lattice's atoms")?;
            let imp = atoms::from_dump(&text, &columns, rate, a.boundary)
                .map_err(|e| format!("{}: {}", a.dump.display(), super::said(&e)))?;
            finish(
                &imp.import,
                &out,
                &format!(
                    "atoms (every {} steps; positions unwrapped by {}; box {} x {})",
                    imp.stride,
                    imp.unwrapped_by,
                    granlat::io::sig(imp.box_side[0], 6),
                    granlat::io::sig(imp.box_side[1], 6)
                ),
            )
        }
    }
}
