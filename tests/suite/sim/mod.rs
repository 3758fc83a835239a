mod allocations;
mod observe;
mod support;
mod seakeeping;
mod synthesis;
mod testbed;
