mod allocations;
mod observe;
mod testbed;
