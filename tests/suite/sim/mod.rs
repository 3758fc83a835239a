mod allocations;
mod observe;
mod seakeeping;
mod support;
mod synthesis;
mod testbed;
