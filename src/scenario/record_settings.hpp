// What the measurements at a driven body's records (src/measure) need to know of the run
// besides the World: the sizes the paper's boxes and steps scale with, and the [analysis]
// table; for a pullout from its configuration, for a scene from its protocol
// (bodyRecordSettings, scenario/scene.hpp).
// The friction coefficient and the body's velocity are not here: they are read from the
// World at each record (its contact law and the body's own velocity), so that a scene
// and a pullout are measured alike.
#pragma once

#include "scenario/pullout_config.hpp"

namespace polydem {

struct RecordSettings {
  double plateWidth = 0.4;    ///< m, the recorded body's width (boxes and steps scale with it)
  double boxWidth = 1.0;      ///< m, the bed's region [0, boxWidth]
  double meanRadius = 0.005;  ///< m, the grains' mean radius (columns and cells of the fields)
  AnalysisConfig analysis;
};

inline RecordSettings recordSettingsOf(const PulloutConfig& config) {
  return {config.plate.width, config.box.width, config.grains.meanRadius, config.analysis};
}

}  // namespace polydem
