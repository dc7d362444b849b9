#include "group_plate.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace facelab::test {
namespace {

cv::Mat wrap(RgbPlate& plate) { return cv::Mat(plate.height, plate.width, CV_8UC3, plate.rgb.data()); }
cv::Mat wrap(const RgbPlate& plate) {
  return cv::Mat(plate.height, plate.width, CV_8UC3, const_cast<std::uint8_t*>(plate.rgb.data()));
}

}  // namespace

RgbPlate textured_background(int width, int height, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat sum(height, width, CV_32FC3, cv::Scalar::all(0));
  double amplitude = 40;
  for (int cell = 256; cell >= 2; cell /= 2, amplitude *= 0.7) {
    cv::Mat coarse(height / cell + 2, width / cell + 2, CV_32FC3);
    rng.fill(coarse, cv::RNG::NORMAL, 0, amplitude);
    // Muted: each blob's colour is mostly its brightness.
    std::vector<cv::Mat> channels;
    cv::split(coarse, channels);
    const cv::Mat grey = (channels[0] + channels[1] + channels[2]) / 3;
    for (cv::Mat& c : channels) c = 0.6 * grey + 0.4 * c;
    cv::merge(channels, coarse);
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
    sum += fine(cv::Rect(0, 0, width, height));
  }
  sum += cv::Scalar(120, 115, 105);
  RgbPlate plate{width, height, std::vector<std::uint8_t>(std::size_t(width) * height * 3)};
  sum.convertTo(wrap(plate), CV_8UC3);
  return plate;
}

std::array<float, 4> paste_face(RgbPlate& plate, const RgbPlate& photo, const std::array<float, 4>& face_box,
                                float width, float x, float y, float blur_sigma) {
  const double s = width / (face_box[2] - face_box[0]);
  const float height = float(s * (face_box[3] - face_box[1]));
  // Shrinking by warpAffine's bilinear taps would alias; a pre-blur of half a target pixel (into a copy: the
  // photo is the caller's) stands in for area averaging.
  cv::Mat source;
  if (s < 1)
    cv::GaussianBlur(wrap(photo), source, cv::Size(), 0.5 / s);
  else
    source = wrap(photo);
  // Continuous coordinates: plate = s · photo + (x − s · x0, y − s · y0); OpenCV's matrix maps pixel indices.
  const double tx = x - s * face_box[0], ty = y - s * face_box[1];
  const cv::Matx23d to_plate(s, 0, tx + 0.5 * s - 0.5, 0, s, ty + 0.5 * s - 0.5);
  cv::Mat placed;
  cv::warpAffine(source, placed, to_plate, cv::Size(plate.width, plate.height), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  // The head and a little around it: an ellipse 1.7× the box wide and 2× as tall, feathered.
  cv::Mat matte(plate.height, plate.width, CV_32F, cv::Scalar(0));
  const cv::Point2f centre(x + width / 2, y + height / 2);
  cv::ellipse(matte, cv::RotatedRect(centre, cv::Size2f(1.7f * width, 2.0f * height), 0), cv::Scalar(1), -1);
  cv::GaussianBlur(matte, matte, cv::Size(), std::max(1.0f, 0.08f * width));
  cv::Mat target = wrap(plate);
  cv::Mat face_f, plate_f, matte3;
  placed.convertTo(face_f, CV_32FC3);
  target.convertTo(plate_f, CV_32FC3);
  cv::merge(std::vector<cv::Mat>{matte, matte, matte}, matte3);
  cv::Mat blended = face_f.mul(matte3) + plate_f.mul(cv::Scalar::all(1) - matte3);
  blended.convertTo(target, CV_8UC3);
  if (blur_sigma > 0) {
    const cv::Rect around = cv::Rect(int(centre.x - 1.5f * width), int(centre.y - 1.5f * height), int(3 * width),
                                     int(3 * height)) &
                            cv::Rect(0, 0, plate.width, plate.height);
    cv::Mat region = target(around);
    cv::GaussianBlur(region.clone(), region, cv::Size(), blur_sigma);
  }
  return {x, y, x + width, y + height};
}

RgbPlate placed_smaller(const RgbPlate& image, double scale, int x, int y, int width, int height,
                        float blur_sigma) {
  RgbPlate plate{width, height, std::vector<std::uint8_t>(std::size_t(width) * height * 3, 0)};
  const cv::Size size(int(std::lround(image.width * scale)), int(std::lround(image.height * scale)));
  cv::Mat target = wrap(plate);
  cv::Mat part = target(cv::Rect(x, y, size.width, size.height));
  cv::resize(wrap(image), part, size, 0, 0, cv::INTER_AREA);
  if (blur_sigma > 0) cv::GaussianBlur(target.clone(), target, cv::Size(), blur_sigma);
  return plate;
}

}  // namespace facelab::test
