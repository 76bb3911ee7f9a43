// The subcommands of `pse`. Each takes the arguments after its name and
// returns the process exit code; errors are thrown as pse::Error and reported
// by main().
#pragma once

#include <string>
#include <vector>

namespace pse::tools {

using Args = std::vector<std::string>;

int ConfigCheck(const Args& args);  // pse config check FILE
int BenchBus(const Args& args);     // pse bench bus [--json]
int BenchSim(const Args& args);     // pse bench sim [--json]
int BenchInference(const Args& args);  // pse bench inference [--json]
int BenchReplay(const Args& args);     // pse bench replay [--json]
int BenchLearner(const Args& args);    // pse bench learner [--json]
int BenchLearners(const Args& args);   // pse bench learners [--json]
int BenchPipeline(const Args& args);   // pse bench pipeline [--json]
int BenchTrain(const Args& args);      // pse bench train [--config FILE] [--steps N] [--json]
int Quantify(const Args& args);     // pse quantify --task T --level L
int Render(const Args& args);       // pse render --task T --out FILE.png
int Train(const Args& args);        // pse train --config FILE
int Up(const Args& args);           // pse up --config FILE [--actors N] [--duration S]
int Status(const Args& args);       // pse status --run RUN
int Experiment(const Args& args);
int PullWeights(const Args& args);  // pse pull-weights --run RUN [--out FILE] [--wait S] [--export FILE.onnx]
int Mocap(const Args& args);         // pse mocap --config C [--episodes N] [--speed X]
int Robots(const Args& args);        // pse robots --config C --weights F [--robots 8]
int Export(const Args& args);        // pse export --weights F --onnx OUT.onnx
int Chaos(const Args& args);         // pse chaos --config C --minutes M --actors N --seed S
int Soak(const Args& args);          // pse soak --config C --minutes M --actors N
int SecurityInit(const Args& args);  // pse security init --out DIR [--roles …] [--days N]
int Eval(const Args& args);         // pse eval --weights FILE --task T --level L --episodes N   // pse experiment --config FILE --variants … --levels … --seeds N

}  // namespace pse::tools
