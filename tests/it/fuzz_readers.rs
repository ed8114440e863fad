//! Thousands of random and mutated byte strings through every reader: none
//! may panic (errors are expected and fine). Seeded, so a failure repeats;
//! the failing input is written to `target/fuzz-failure-<format>.bin`.

use crate::support;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use flatcut::mesh::{
    Format, Mesh, PlyColors, PlyEncoding, ReadOptions, read_bytes, write_obj_to, write_off_to,
    write_ply_to, write_stl_to,
};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const FORMATS: [Format; 4] = [Format::Stl, Format::Obj, Format::Ply, Format::Off];

/// Valid files of every format and encoding, from a small mesh with a
/// shared vertex, to mutate.
fn seeds() -> Vec<Vec<u8>> {
    let mesh = Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.5],
            [0.5, 0.5, -1.0],
        ],
        vec![[0, 1, 2], [0, 2, 3], [1, 4, 2], [0, 4, 1]],
    );
    let uv = vec![[0.0, 0.0]; 5];
    let colors = vec![[1u8, 2, 3]; 4];
    let mut out = Vec::new();
    let mut add = |f: &mut dyn FnMut(&mut Vec<u8>) -> std::io::Result<()>| {
        let mut b = Vec::new();
        f(&mut b).unwrap();
        out.push(b);
    };
    add(&mut |b| write_stl_to(b, &mesh, true));
    add(&mut |b| write_stl_to(b, &mesh, false));
    add(&mut |b| write_obj_to(b, &mesh, Some(&uv)));
    add(&mut |b| write_off_to(b, &mesh));
    for enc in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        add(&mut |b| write_ply_to(b, &mesh, enc, PlyColors::Face(&colors)));
    }
    out.push(
        b"OFF\n# c\n4 2 0\n0 0 0 1 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 9 9 9\n3 0 1 3\n".to_vec(),
    );
    out.push(b"v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nf -3/1 -2//1 -1/1/1 1\ng x\n".to_vec());
    out
}

/// Tokens that make parsers take unusual paths.
const SPICE: &[&[u8]] = &[
    b"0",
    b"-1",
    b"4294967295",
    b"4294967296",
    b"99999999999999999999",
    b"nan",
    b"inf",
    b"-0",
    b"1e308",
    b"\n",
    b" ",
    b"#",
    b"/",
    b"//",
    b"f",
    b"v",
    b"solid",
    b"endloop",
    b"facet",
    b"outer loop",
    b"vertex",
    b"element face 4000000000\n",
    b"property list uint uint vertex_indices\n",
    b"end_header\n",
    b"OFF",
    b"ply\n",
    b"\xff\xff\xff\xff",
    b"\0\0\0\0",
];

fn mutate(rng: &mut SmallRng, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut b = seeds[rng.random_range(0..seeds.len())].clone();
    for _ in 0..rng.random_range(1..=4) {
        let at = rng.random_range(0..=b.len());
        match rng.random_range(0..7) {
            0 if !b.is_empty() => {
                let i = rng.random_range(0..b.len());
                b[i] ^= 1 << rng.random_range(0..8);
            }
            1 if !b.is_empty() => {
                let i = rng.random_range(0..b.len());
                b[i] = rng.random();
            }
            2 => b.truncate(at),
            3 => {
                let other = &seeds[rng.random_range(0..seeds.len())];
                let from = rng.random_range(0..=other.len());
                b.truncate(at);
                b.extend_from_slice(&other[from..]);
            }
            4 => {
                let s = SPICE[rng.random_range(0..SPICE.len())];
                b.splice(at..at, s.iter().copied());
            }
            5 => {
                // Overwrite a binary STL / PLY count-sized field with an extreme value.
                let v: u32 = if rng.random() { u32::MAX } else { rng.random() };
                let end = (at + 4).min(b.len());
                b.splice(at..end, v.to_le_bytes());
            }
            _ => {
                let n = rng.random_range(0..64);
                let junk: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                b.splice(at..at, junk);
            }
        }
    }
    b
}

fn feed(bytes: &[u8], opts: &ReadOptions) {
    for format in FORMATS {
        let run = catch_unwind(AssertUnwindSafe(|| {
            let _ = read_bytes(bytes, format, Path::new("fuzz"), opts);
        }));
        if run.is_err() {
            let out = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("target/fuzz-failure-{format:?}.bin"));
            let _ = std::fs::write(&out, bytes);
            panic!(
                "{format:?} reader panicked; input saved to {}",
                out.display()
            );
        }
    }
}

#[test]
fn mutated_valid_files_never_panic() {
    let mut seeds = seeds();
    for s in &seeds {
        // The seeds themselves are valid in their own format.
        assert!(
            FORMATS
                .iter()
                .any(|&f| read_bytes(s, f, Path::new("seed"), &ReadOptions::default()).is_ok())
        );
    }
    // And the start of a real file (cut off, so itself an error).
    if let Some(dir) = support::shared_meshes()
        && let Ok(head) = std::fs::read(dir.join("head.off"))
    {
        seeds.push(head[..head.len().min(6000)].to_vec());
    }
    let mut rng = SmallRng::seed_from_u64(0x5eed_f1a7);
    let small = ReadOptions {
        max_triangles: 1000,
        weld_tolerance: 0.0,
        ..ReadOptions::default()
    };
    let welding = ReadOptions {
        weld_tolerance: 0.3,
        ..small.clone()
    };
    for i in 0..40_000 {
        let b = mutate(&mut rng, &seeds);
        feed(&b, if i % 5 == 0 { &welding } else { &small });
    }
}

#[test]
fn random_bytes_never_panic() {
    let mut rng = SmallRng::seed_from_u64(7);
    let opts = ReadOptions {
        max_triangles: 1000,
        ..ReadOptions::default()
    };
    let alphabet = b"0123456789 .-+e\n/#fvOFplyend_headerlementpropertysolidfacetvertexloop";
    for i in 0..10_000 {
        let n = rng.random_range(0..300);
        let b: Vec<u8> = if i % 2 == 0 {
            (0..n).map(|_| rng.random()).collect()
        } else {
            (0..n)
                .map(|_| alphabet[rng.random_range(0..alphabet.len())])
                .collect()
        };
        feed(&b, &opts);
    }
}
