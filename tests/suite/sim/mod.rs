mod allocations;
mod testbed;
