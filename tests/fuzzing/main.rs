//! The fuzz tests, one binary of their own: they measure memory with a counting allocator
//! (per thread, so that parallel tests do not blur each other's peaks), which is this binary's
//! global allocator.

#[path = "../suite/common/counting.rs"]
mod counting;

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

mod fuzz;
mod fuzz_netcdf;
