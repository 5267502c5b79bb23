// NMEA parser unit tests. Expected values come from the published example sentences of the NMEA 0183
// reference summaries (gpsinformation.org "NMEA data", Dale DePriest; also quoted in the u-blox and SiRF
// manuals), decoded by hand: ddmm.mmm -> degrees, knots * 1852/3600 -> m/s. Checksums of modified sentences
// are computed in the test.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "drivers/nmea/nmea.hpp"

namespace nmea = tn::drivers::nmea;
using nmea::ParseError;

namespace {

// "$" + body + "*hh" with the XOR checksum computed here, independently of the parser.
std::string WithChecksum(const std::string& body) {
  unsigned x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char hex[4];
  std::snprintf(hex, sizeof hex, "%02X", x);
  return "$" + body + "*" + hex;
}

ParseError Parse(const std::string& s, nmea::Sentence& out) {
  return nmea::ParseSentence(s.data(), s.size(), out);
}

}  // namespace

TEST(NmeaParser, PublishedGgaExample) {
  nmea::Sentence s;
  ASSERT_EQ(Parse("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47", s), ParseError::kOk);
  EXPECT_EQ(s.type, nmea::SentenceType::kGga);
  EXPECT_EQ(s.talker, nmea::Talker::kGps);
  EXPECT_TRUE(s.gga.time.valid);
  EXPECT_EQ(s.gga.time.ms, (12u * 3600u + 35u * 60u + 19u) * 1000u);
  EXPECT_NEAR(s.gga.lat_deg, 48.0 + 7.038 / 60.0, 1e-12);
  EXPECT_NEAR(s.gga.lon_deg, 11.0 + 31.0 / 60.0, 1e-12);
  EXPECT_EQ(s.gga.quality, 1);
  EXPECT_EQ(s.gga.sats_used, 8);
  EXPECT_FLOAT_EQ(s.gga.hdop, 0.9f);
  EXPECT_FLOAT_EQ(s.gga.alt_msl_m, 545.4f);
  EXPECT_FLOAT_EQ(s.gga.geoid_sep_m, 46.9f);
}

TEST(NmeaParser, PublishedRmcExample) {
  nmea::Sentence s;
  ASSERT_EQ(Parse("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A", s),
            ParseError::kOk);
  EXPECT_TRUE(s.rmc.status_valid);
  EXPECT_NEAR(s.rmc.speed_mps, 22.4 * 1852.0 / 3600.0, 1e-5);
  EXPECT_FLOAT_EQ(s.rmc.track_deg, 84.4f);
  EXPECT_TRUE(s.rmc.date.valid);
  EXPECT_EQ(s.rmc.date.year, 1994);
  EXPECT_EQ(s.rmc.date.month, 3);
  EXPECT_EQ(s.rmc.date.day, 23);
  EXPECT_TRUE(s.rmc.has_magvar);
  EXPECT_FLOAT_EQ(s.rmc.magvar_deg, -3.1f);
}

TEST(NmeaParser, PublishedGsaGsvVtgGllExamples) {
  nmea::Sentence s;
  ASSERT_EQ(Parse("$GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1*39", s), ParseError::kOk);
  EXPECT_EQ(s.gsa.fix_mode, 3);
  ASSERT_EQ(s.gsa.prn_count, 5);
  EXPECT_EQ(s.gsa.prns[0], 4);
  EXPECT_EQ(s.gsa.prns[4], 24);
  EXPECT_FLOAT_EQ(s.gsa.pdop, 2.5f);
  EXPECT_FLOAT_EQ(s.gsa.hdop, 1.3f);
  EXPECT_FLOAT_EQ(s.gsa.vdop, 2.1f);

  ASSERT_EQ(Parse("$GPGSV,2,1,08,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45*75", s),
            ParseError::kOk);
  EXPECT_EQ(s.gsv.total_msgs, 2);
  EXPECT_EQ(s.gsv.msg_num, 1);
  EXPECT_EQ(s.gsv.sats_in_view, 8);
  ASSERT_EQ(s.gsv.sat_count, 4);
  EXPECT_EQ(s.gsv.sats[2].prn, 12);
  EXPECT_EQ(s.gsv.sats[2].elevation_deg, 7);
  EXPECT_EQ(s.gsv.sats[2].azimuth_deg, 344);
  EXPECT_EQ(s.gsv.sats[2].snr_dbhz, 39);

  ASSERT_EQ(Parse("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48", s), ParseError::kOk);
  EXPECT_FLOAT_EQ(s.vtg.track_deg, 54.7f);
  EXPECT_NEAR(s.vtg.speed_mps, 5.5 * 1852.0 / 3600.0, 1e-5);

  ASSERT_EQ(Parse("$GPGLL,4916.45,N,12311.12,W,225444,A,*1D", s), ParseError::kOk);
  EXPECT_NEAR(s.gll.lat_deg, 49.0 + 16.45 / 60.0, 1e-12);
  EXPECT_NEAR(s.gll.lon_deg, -(123.0 + 11.12 / 60.0), 1e-12);
  EXPECT_EQ(s.gll.time.ms, (22u * 3600u + 54u * 60u + 44u) * 1000u);
  EXPECT_TRUE(s.gll.has_position);
}

TEST(NmeaParser, AnyTalker) {
  const struct {
    const char* id;
    nmea::Talker talker;
  } cases[] = {{"GP", nmea::Talker::kGps},     {"GN", nmea::Talker::kGnss},   {"GL", nmea::Talker::kGlonass},
               {"GA", nmea::Talker::kGalileo}, {"BD", nmea::Talker::kBeidou}, {"GB", nmea::Talker::kBeidou},
               {"GQ", nmea::Talker::kOther}};
  for (const auto& c : cases) {
    nmea::Sentence s;
    const std::string line =
        WithChecksum(std::string(c.id) + "GGA,123519,4807.038,S,01131.000,W,1,08,0.9,545.4,M,46.9,M,,");
    ASSERT_EQ(Parse(line, s), ParseError::kOk) << line;
    EXPECT_EQ(s.talker, c.talker) << c.id;
    EXPECT_STREQ(s.talker_id, c.id);
    EXPECT_NEAR(s.gga.lat_deg, -(48.0 + 7.038 / 60.0), 1e-12);
    EXPECT_NEAR(s.gga.lon_deg, -(11.0 + 31.0 / 60.0), 1e-12);
  }
}

TEST(NmeaParser, TrailingCrLfAndLowercaseChecksumAccepted) {
  nmea::Sentence s;
  EXPECT_EQ(Parse("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n", s), ParseError::kOk);
  EXPECT_EQ(Parse("$GPGLL,4916.45,N,12311.12,W,225444,A,*1d", s), ParseError::kOk);
}

TEST(NmeaParser, UnsupportedButWellFormed) {
  nmea::Sentence s;
  EXPECT_EQ(Parse(WithChecksum("GPZDA,201530.00,04,07,2002,00,00"), s), ParseError::kUnsupported);
  EXPECT_EQ(Parse(WithChecksum("PSRF100,1,9600,8,1,0"), s), ParseError::kUnsupported);
  EXPECT_EQ(s.type, nmea::SentenceType::kUnsupported);
}

TEST(NmeaParser, MalformedSentencesRejectedWithReason) {
  const std::string gga = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
  const struct {
    std::string line;
    ParseError expected;
  } cases[] = {
      {"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*48", ParseError::kBadChecksum},
      {"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", ParseError::kNoChecksum},
      {"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*4", ParseError::kNoChecksum},
      {"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*G7", ParseError::kNoChecksum},
      {"GPGGA,123519*00", ParseError::kNoStart},
      {"", ParseError::kNoStart},
      {"$" + std::string(200, 'A'), ParseError::kTooLong},
      {WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545\x01.4,M,46.9,M,,"),
       ParseError::kBadCharacter},
      {WithChecksum("GPgGA,123519"), ParseError::kBadAddress},
      {WithChecksum("GPGGAX,123519"), ParseError::kBadAddress},
      {WithChecksum("GPGGA,123519,4807.038,N"), ParseError::kFieldCount},
      {WithChecksum(gga + ",1,2,3"), ParseError::kFieldCount},
      {WithChecksum(gga + ",1.8,2"), ParseError::kFieldCount},
      {WithChecksum(gga + ",x"), ParseError::kBadField},
      // Field ranges: minutes >= 60, bad hemisphere, hour 25, lat > 90, quality 9, letters in a number,
      // half a position, sats with 3 digits, altitude unit not M.
      {WithChecksum("GPGGA,123519,4860.000,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,X,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,253519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,9107.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,9,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,5x5.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,N,,,1,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,108,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,F,46.9,M,,"), ParseError::kBadField},
      {WithChecksum("GPGGA,123519,4807.038,N,18131.000,E,1,08,0.9,545.4,M,46.9,M,,"), ParseError::kBadField},
      // RMC: status letter, 31 February, 29 February 2001 (not leap), track > 360, negative speed.
      {WithChecksum("GPRMC,123519,X,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W"),
       ParseError::kBadField},
      {WithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,310294,003.1,W"),
       ParseError::kBadField},
      {WithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,290201,003.1,W"),
       ParseError::kBadField},
      {WithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,361.0,230394,003.1,W"),
       ParseError::kBadField},
      {WithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,-22.4,084.4,230394,003.1,W"),
       ParseError::kBadField},
      // GSA mode 4, PRN 0; GSV message 3 of 2, azimuth 360, 5 satellites; VTG unit letter.
      {WithChecksum("GPGSA,A,4,04,05,,09,12,,,24,,,,,2.5,1.3,2.1"), ParseError::kBadField},
      {WithChecksum("GPGSA,A,3,00,05,,09,12,,,24,,,,,2.5,1.3,2.1"), ParseError::kBadField},
      {WithChecksum("GPGSV,2,3,08,01,40,083,46"), ParseError::kBadField},
      {WithChecksum("GPGSV,2,1,08,01,40,360,46"), ParseError::kBadField},
      {WithChecksum("GPGSV,2,1,08,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45,15,1,1,1"),
       ParseError::kFieldCount},
      {WithChecksum("GPVTG,054.7,X,034.4,M,005.5,N,010.2,K"), ParseError::kBadField},
  };
  for (const auto& c : cases) {
    nmea::Sentence s;
    s.gga.quality = 7;  // stale data must be cleared on error
    EXPECT_EQ(Parse(c.line, s), c.expected) << c.line;
    EXPECT_EQ(s.type, nmea::SentenceType::kUnsupported) << c.line;
    EXPECT_EQ(s.gga.quality, 0) << c.line;
  }
}

TEST(NmeaParser, EmptyOptionalFieldsAreAbsentNotZero) {
  nmea::Sentence s;
  // Motorola T805 "searching" GGA from the gpsd capture: no position, quality 0, no altitude.
  ASSERT_EQ(Parse("$GPGGA,212607.891,,,,,0,00,,,M,0.0,M,,0000*56", s), ParseError::kOk);
  EXPECT_FALSE(s.gga.has_position);
  EXPECT_FALSE(s.gga.has_hdop);
  EXPECT_FALSE(s.gga.has_alt);
  EXPECT_EQ(s.gga.time.ms, (21u * 3600u + 26u * 60u + 7u) * 1000u + 891u);
  // RMC with status V: a position, if any, is not a fix.
  ASSERT_EQ(Parse(WithChecksum("GPRMC,123519,V,4807.038,N,01131.000,E,022.4,084.4,230394,,"), s),
            ParseError::kOk);
  EXPECT_FALSE(s.rmc.has_position);
  EXPECT_FALSE(s.rmc.has_speed);
  EXPECT_TRUE(s.rmc.date.valid);
}

TEST(LineAssembler, ResynchronisesAfterGarbageAndTruncation) {
  nmea::LineAssembler a;
  const std::string good = "$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48";
  // Garbage, a line cut off by a new '$' (lost bytes on the wire), a good line, binary junk, an overlong
  // line, and the good line again.
  std::string stream = "\x01\xff garbage $GPGGA,123519,4807.0" + good + "\r\n" +
                       std::string("\x00\x10\x80", 3) + "$" + std::string(300, 'X') + "\r\n" + good + "\n";
  std::vector<std::string> lines;
  for (char c : stream) {
    if (a.Push(static_cast<std::uint8_t>(c))) lines.emplace_back(a.Line(), a.Length());
  }
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], good);
  EXPECT_EQ(lines[1], good);
  EXPECT_EQ(a.TruncatedLines(), 1u);
  EXPECT_EQ(a.OverlongLines(), 1u);
  EXPECT_EQ(a.GarbageBytes(), std::strlen("\x01\xff garbage ") + 3);
  nmea::Sentence s;
  EXPECT_EQ(nmea::ParseSentence(lines[0].data(), lines[0].size(), s), ParseError::kOk);
}

TEST(FixAssembler, MergesOneCycleAndTakesModeFromGsa) {
  nmea::FixAssembler fa;
  nmea::Fix fix;
  nmea::Sentence s;
  const std::string cycle1[] = {
      "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47",
      WithChecksum("GPGSA,A,2,04,05,,09,12,,,24,,,,,2.5,1.3,2.1"),  // 2D per GSA: no altitude in the fix
      "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A",
  };
  for (const auto& l : cycle1) {
    ASSERT_EQ(Parse(l, s), ParseError::kOk) << l;
    EXPECT_FALSE(fa.Add(s, fix));
  }
  ASSERT_EQ(Parse(WithChecksum("GPGGA,123520,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), s),
            ParseError::kOk);
  ASSERT_TRUE(fa.Add(s, fix));
  EXPECT_EQ(fix.time.ms, (12u * 3600u + 35u * 60u + 19u) * 1000u);
  EXPECT_EQ(fix.date.year, 1994);
  EXPECT_EQ(fix.mode, nmea::FixMode::k2d);
  EXPECT_FALSE(fix.has_alt);
  EXPECT_TRUE(fix.has_speed);
  EXPECT_NEAR(fix.speed_mps, 22.4 * 1852.0 / 3600.0, 1e-5);
  EXPECT_FLOAT_EQ(fix.pdop, 2.5f);
  EXPECT_EQ(fix.sentences, 3);
  // The next cycle (GGA only, with altitude) is 3D and keeps the date.
  ASSERT_TRUE(fa.Flush(fix));
  EXPECT_EQ(fix.mode, nmea::FixMode::k3d);
  EXPECT_TRUE(fix.has_alt);
  EXPECT_EQ(fix.date.day, 23);
  EXPECT_FALSE(fa.Flush(fix));
}
