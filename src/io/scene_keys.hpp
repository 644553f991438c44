// The keys of a scene file, each described once (io/key_table): those of [scene],
// [output] and [analysis], of each kind of element of an array of tables ([[material]],
// [[deposit]], [[record]], ...) and of each kind of [[stage]] (one table per stage kind
// of scenario/protocol.hpp), and the names of the keys that the reader takes by hand
// (shapes, tables over time, material names, references). The reader
// (io/scene_reader.cpp) and the writer (io/scene_writer.cpp) both take their keys from
// here, so that what one writes the other reads.
//
// Private to src/io, as io/key_table is.
#pragma once

#include "io/key_table.hpp"
#include "scenario/protocol.hpp"
#include "scenario/scene_config.hpp"

#include <string>
#include <vector>

namespace polydem {

/// [scene], [output] and [analysis], their keys named "scene.dt", "output.energy_period",
/// "analysis.box_side".
const KeyTable<SceneConfig>& sceneKeys();

/// What a retired step count of [output] says after "key 'output.TABLE_interval' ".
std::string retiredIntervalMessage(const std::string& table);

/// [[material]]
const KeyTable<SceneMaterial>& materialKeys();
/// [[deposit]] (a scene without [[stage]] list)
const KeyTable<DepositSettings>& depositKeys();
/// [[record]] of kind "body"
const KeyTable<BodyRecordSchedule>& bodyRecordKeys();
/// [[record]] of kind "bed"
const KeyTable<BedReportSchedule>& bedRecordKeys();

/// The keys of a [[stage]] of the kind that `stage` holds, besides 'name', 'kind' and
/// those read by hand: a table over ProtocolStage that reads into and writes that
/// kind's settings (`stage` must keep that kind).
const KeyTable<ProtocolStage>& stageKeys(const ProtocolStage& stage);

/// The kinds of element a scene file has as arrays of tables: "material", "contact",
/// "grain", ..., "stage", "record".
const std::vector<std::string>& elementKinds();

/// Whether `polydem resume --set` may change `key` ("scene.dt", "contact[0].mu",
/// "stage[2].max_settle_time") of a run of `config`: the key table's mark of the key, of
/// its [[contact]] or of its stage's kind; false for an unknown key.
bool sceneKeyResumable(const SceneConfig& config, const std::string& key);
/// The keys sceneKeyResumable lets through, in words for a message.
std::string sceneResumableKeys();

/// Every key an element of `kind` may have, sorted; for "stage" those of every stage kind.
std::vector<std::string> elementKeys(const std::string& kind);

}  // namespace polydem
