/// mimic.learners.diffusion: the diffusion policy's learner — chunk datasets with the 579 and
/// MS-DP windowing, the two training recipes (course, maniskill), the train step, and the
/// collect → train → evaluate pipeline behind `mimic train --algo diffusion`.
export module mimic.learners.diffusion;
export import :chunks;
export import :trainer;
export import :records;
export import :resume;
export import :run;
export import :cli;
