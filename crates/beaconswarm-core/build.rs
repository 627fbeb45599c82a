//! Stamps the core with a hash of its own sources, so stored results name the exact
//! model that made them (`core_version` = "<crate version>+<source hash>").

use std::fs;
use std::path::Path;

fn visit(dir: &Path, files: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            visit(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
}

fn main() {
    let mut files = Vec::new();
    // The directory too, so that a new source file re-stamps the build.
    println!("cargo:rerun-if-changed=src");
    visit(Path::new("src"), &mut files);
    files.sort();
    // FNV-1a over the sorted sources: stable across machines and toolchains.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for path in &files {
        println!("cargo:rerun-if-changed={}", path.display());
        for byte in path
            .to_string_lossy()
            .bytes()
            .chain(fs::read(path).unwrap_or_default())
        {
            hash ^= byte as u64;
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    }
    println!(
        "cargo:rustc-env=BEACONSWARM_SOURCE_HASH={:012x}",
        hash & 0xffff_ffff_ffff
    );
}
