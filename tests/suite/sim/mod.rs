mod allocations;
mod observe;
mod seakeeping;
mod synthesis;
mod testbed;
