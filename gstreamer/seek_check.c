/*
 * mmv_gst_seek_check STREAM MD5FILE K...: plays STREAM through
 * filesrc ! mmvdemux ! mmvdec ! appsink and checks, against the conformance
 * MD5s (one "<md5>  <frame>" line per frame), that the preroll frame is frame
 * 0, that after a flushing accurate seek to the time of frame K (paused) the
 * preroll frame is K, and that playing on from the last seek yields K, K+1,
 * ... up to the last frame, then EOS. Exits 0 when all hold.
 */
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char md5s[4096][33];
static int n_md5;

/* The MD5 of the visible bytes of a sample's frame; its PTS into *pts. */
static int sample_md5(GstSample* s, char out[33], GstClockTime* pts, GstVideoInfo* info) {
  GstBuffer* b = gst_sample_get_buffer(s);
  if (!b || !gst_video_info_from_caps(info, gst_sample_get_caps(s))) return -1;
  GstVideoFrame f;
  if (!gst_video_frame_map(&f, info, b, GST_MAP_READ)) return -1;
  GChecksum* c = g_checksum_new(G_CHECKSUM_MD5);
  gsize row = (gsize)GST_VIDEO_INFO_WIDTH(info) * (gsize)GST_VIDEO_INFO_COMP_PSTRIDE(info, 0);
  const guint8* data = GST_VIDEO_FRAME_PLANE_DATA(&f, 0);
  for (gint y = 0; y < GST_VIDEO_INFO_HEIGHT(info); y++)
    g_checksum_update(c, data + (gsize)y * (gsize)GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0), (gssize)row);
  g_strlcpy(out, g_checksum_get_string(c), 33);
  g_checksum_free(c);
  gst_video_frame_unmap(&f);
  *pts = GST_BUFFER_PTS(b);
  return 0;
}

static GstClockTime frame_time(const GstVideoInfo* info, int k) {
  return gst_util_uint64_scale((guint64)k, GST_SECOND * (guint64)info->fps_d, (guint64)info->fps_n);
}

/* Checks a sample against frame k; consumes the sample. */
static int check(GstSample* s, int k, const char* what, GstVideoInfo* info) {
  char m[33];
  GstClockTime pts = 0;
  if (!s) {
    fprintf(stderr, "%s: no frame (expected frame %d)\n", what, k);
    return 1;
  }
  int bad = sample_md5(s, m, &pts, info) != 0 || k >= n_md5 || strcmp(m, md5s[k]) != 0;
  gst_sample_unref(s);
  if (!bad && pts != frame_time(info, k)) bad = 1;
  if (bad) fprintf(stderr, "%s: expected frame %d (%s), got md5 %s pts %" GST_TIME_FORMAT "\n", what, k,
                   k < n_md5 ? md5s[k] : "?", m, GST_TIME_ARGS(pts));
  return bad;
}

int main(int argc, char** argv) {
  gst_init(&argc, &argv);
  if (argc < 4) {
    fprintf(stderr, "usage: %s STREAM MD5FILE K...\n", argv[0]);
    return 2;
  }
  FILE* fp = fopen(argv[2], "r");
  char line[256];
  while (fp && n_md5 < 4096 && fgets(line, sizeof line, fp)) {
    if (strlen(line) >= 32) g_strlcpy(md5s[n_md5++], line, 33);
  }
  if (fp) fclose(fp);
  if (n_md5 == 0) {
    fprintf(stderr, "no MD5s in %s\n", argv[2]);
    return 2;
  }
  gchar* loc = g_strescape(argv[1], NULL);
  gchar* desc = g_strdup_printf("filesrc location=\"%s\" ! mmvdemux ! mmvdec ! appsink name=sink sync=false", loc);
  GError* err = NULL;
  GstElement* pipe = gst_parse_launch(desc, &err);
  g_free(desc);
  g_free(loc);
  if (!pipe) {
    fprintf(stderr, "pipeline: %s\n", err->message);
    return 1;
  }
  GstAppSink* sink = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(pipe), "sink"));
  int failures = 0, last = 0;
  GstVideoInfo info;
  gst_element_set_state(pipe, GST_STATE_PAUSED);
  if (gst_element_get_state(pipe, NULL, NULL, 10 * GST_SECOND) != GST_STATE_CHANGE_SUCCESS) {
    fprintf(stderr, "pipeline did not preroll\n");
    return 1;
  }
  failures += check(gst_app_sink_pull_preroll(sink), 0, "preroll", &info);
  for (int a = 3; a < argc && failures == 0; a++) {
    last = atoi(argv[a]);
    if (!gst_element_seek_simple(pipe, GST_FORMAT_TIME, GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE,
                                 (gint64)frame_time(&info, last))) {
      fprintf(stderr, "seek to frame %d refused\n", last);
      failures++;
      break;
    }
    gst_element_get_state(pipe, NULL, NULL, 10 * GST_SECOND);
    gchar* what = g_strdup_printf("seek to frame %d", last);
    int bad = check(gst_app_sink_pull_preroll(sink), last, what, &info);
    if (!bad) printf("%s: ok\n", what);
    g_free(what);
    failures += bad;
  }
  if (failures == 0) { /* play on from the last seek point to the end */
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    int k = last;
    GstSample* s;
    while ((s = gst_app_sink_try_pull_sample(sink, 10 * GST_SECOND)) != NULL) {
      failures += check(s, k, "playing", &info);
      k++;
    }
    if (k != n_md5 || !gst_app_sink_is_eos(sink)) {
      fprintf(stderr, "playing from frame %d: %d frames, then %s (expected %d frames, EOS)\n", last, k - last,
              gst_app_sink_is_eos(sink) ? "EOS" : "a timeout", n_md5 - last);
      failures++;
    } else {
      printf("played frames %d..%d: ok\n", last, k - 1);
    }
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  return failures ? 1 : 0;
}
