//! Compiles the C kernel at -O3 for the host CPU, without contraction into
//! fused multiply-adds (the Rust core does not contract either).
fn main() {
    println!("cargo:rerun-if-changed=kernel.c");
    cc::Build::new()
        .file("kernel.c")
        .opt_level(3)
        .flag("-march=native")
        .flag("-ffp-contract=off")
        .compile("heli_c_kernel");
}
