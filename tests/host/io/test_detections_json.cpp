// The FrankMocap bbox and OpenPose JSON readers on well-formed and damaged
// files. The damaged ones are fuzzer finds kept as cases: a JSON value of the
// wrong type must be a runtime_error naming the file, never nlohmann's
// type_error (which escapes the CLI's error handling and terminates).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "host/io/detections_json.hpp"

namespace vkm::host::io {
namespace {

std::string write_json(const std::string& name, const std::string& text) {
  // The process id keeps two build trees testing at once apart.
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("vkmocap_detections_json_" + std::to_string(::getpid()) + "_" + name + ".json");
  std::ofstream(p) << text;
  return p.string();
}

// The reader's message for `text`, or "" when it reads without error.
std::string bbox_error(const std::string& text) {
  const std::string path = write_json("bbox", text);
  try {
    read_bbox_json(path);
    return "";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    return what;
  }
}

TEST(DetectionsJson, ReadsFrankMocapBoxes) {
  const std::string path = write_json(
      "good", R"({"body_bbox_list": [[10, 20, 30, 60], [0, 0, 0, 0], [5, 5, 40, 80]],
                  "hand_bbox_list": [{"left_hand": [1, 2, 3, 4], "right_hand": null}, {}, {"right_hand": [7, 8, 9, 10]}]})");
  const std::vector<PersonDetection> people = read_bbox_json(path);
  ASSERT_EQ(people.size(), 2u);  // the empty box is no person
  EXPECT_DOUBLE_EQ(people[0].body.h, 60);
  ASSERT_TRUE(people[0].left_hand.has_value());
  EXPECT_DOUBLE_EQ(people[0].left_hand->w, 3);
  EXPECT_FALSE(people[0].right_hand.has_value());
  ASSERT_TRUE(people[1].right_hand.has_value());
  EXPECT_DOUBLE_EQ(people[1].right_hand->x, 7);
}

TEST(DetectionsJson, ListsOfTheWrongTypeAreErrorsNamingTheFile) {
  // The fuzzer's find: a number where the list of bodies belongs.
  EXPECT_NE(bbox_error(R"({"body_bbox_list": 2222222222})").find("body_bbox_list"), std::string::npos);
  EXPECT_NE(bbox_error(R"({"body_bbox_list": {"a": [1, 2, 3, 4]}})").find("body_bbox_list"), std::string::npos);
  EXPECT_NE(bbox_error(R"({"body_bbox_list": [[1, 2, 3, 4]], "hand_bbox_list": 7})").find("hand_bbox_list"),
            std::string::npos);
  EXPECT_NE(bbox_error(R"({"body_bbox_list": [[1, 2, 3, 4]], "hand_bbox_list": {"x": 1}})").find("hand_bbox_list"),
            std::string::npos);
  EXPECT_NE(bbox_error(R"([1, 2, 3])").find("body_bbox_list"), std::string::npos);
  EXPECT_NE(bbox_error(R"({"body_bbox_list": [[1, "2", 3, 4]]})").find("body box"), std::string::npos);
  EXPECT_NE(bbox_error(R"({"body_bbox_list": [[1, 2, 3, 4]], "hand_bbox_list": [{"left_hand": 5}]})").find("hand box"),
            std::string::npos);
  EXPECT_NE(bbox_error("{\"body_bbox_list\": [").find("not valid JSON"), std::string::npos);
  EXPECT_EQ(bbox_error(R"({"body_bbox_list": []})"), "");
  EXPECT_EQ(bbox_error(R"({"body_bbox_list": null, "hand_bbox_list": null})"), "");  // null: an empty list
}

TEST(DetectionsJson, OpenPoseFilesOfTheWrongShapeAreErrorsNamingTheFile) {
  auto openpose_error = [](const std::string& text) -> std::string {
    const std::string path = write_json("openpose", text);
    try {
      read_openpose_json(path);
      return "";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      return e.what();
    }
  };
  EXPECT_NE(openpose_error(R"({"people": 3})").find("people"), std::string::npos);
  EXPECT_NE(openpose_error(R"({"people": [{"pose_keypoints_2d": 3}]})").find("pose_keypoints_2d"), std::string::npos);
  EXPECT_NE(openpose_error(R"({"people": [{"pose_keypoints_2d": [1, 2, 3]}]})").find("75 numbers"), std::string::npos);
  // A person that is not an object has no keypoints: no person, no error.
  EXPECT_EQ(openpose_error(R"({"people": [5, "x", null]})"), "");
}

}  // namespace
}  // namespace vkm::host::io
