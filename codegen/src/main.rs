//! The `eomgen` command-line tool (feature `cli`); see `eomgen --help`.

// Generation allocates many small nodes, vectors and strings: mimalloc takes
// less time per allocation than glibc's malloc. The binary's choice only:
// the library leaves the allocator to the program using it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    eomgen::cli::main()
}
