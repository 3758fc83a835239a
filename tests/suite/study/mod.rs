//! Studies: the same CSV for any thread count and any sharding, the summary statistics
//! against independent computations, the streamed metrics against the recorded run's, and
//! the refusals before any run.

mod metrics;
mod runs;
mod statistics;
