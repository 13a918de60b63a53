/// mimic.autodiff: a reverse-mode tape of coarse tensor ops whose values live in a rewindable arena.
export module mimic.autodiff;
export import :tape;
