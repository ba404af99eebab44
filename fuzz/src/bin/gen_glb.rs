//! Writes the scene a `gltf_bake` fuzz input builds as a `.glb`, for a regression test:
//! `cargo +nightly run --manifest-path fuzz/Cargo.toml --bin gen_glb -- INPUT OUT.glb`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, input, out] = args.as_slice() else {
        eprintln!("usage: gen_glb INPUT OUT.glb");
        std::process::exit(2);
    };
    let data = std::fs::read(input).unwrap_or_else(|e| panic!("{input}: {e}"));
    let g = lumel_fuzz::gen_gltf::scene(&mut arbitrary::Unstructured::new(&data), lumel_fuzz::GLTF_BAKE_ODDS)
        .expect("the generator takes any bytes");
    std::fs::write(out, &g.glb).unwrap_or_else(|e| panic!("{out}: {e}"));
    println!("{out}: outside the ranges: {:?}", g.hostile);
}
