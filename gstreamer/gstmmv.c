/*
 * GStreamer plugin "mmv": morph-map video (.mmv) through the public C API of
 * libmmdec (mmdec.h) only.
 *
 *   mmvdemux: bytes of a .mmv file -> video/x-mmv, one 4-byte buffer per frame
 *             (its frame index, little endian) with PTS and duration from the
 *             frame rate. The whole stream travels in the caps as codec_data.
 *             Pull mode (filesrc) reads the file at once and serves TIME seeks;
 *             push mode collects the bytes until EOS and cannot seek.
 *   mmvdec:   video/x-mmv -> video/x-raw RGB (RGBA for a stream with alpha),
 *             each frame decoded with mmdec_decode_frame (random access).
 *   a typefinder for the file signature, so decodebin and playbin find both.
 */
#include <gst/gst.h>
#include <gst/video/video.h>
#include <mmdec/mmdec.h>
#include <string.h>

GST_DEBUG_CATEGORY_STATIC(mmv_debug);
#define GST_CAT_DEFAULT mmv_debug

static const guint8 mmv_signature[8] = {0x8a, 'M', 'M', 'V', '\r', '\n', 0x1a, '\n'};

/* ------------------------------------------------------------------ mmvdemux */

typedef struct {
  GstElement parent;
  GstPad *sinkpad, *srcpad;
  GByteArray* pending; /* the file's bytes while they arrive */
  GstBuffer* stream;   /* the whole file, once read (NULL before) */
  MmdecStreamInfo info;
  guint32 next_frame;
  GstSegment segment;
  gboolean need_segment, pull_mode;
  guint32 seqnum; /* of the last seek, for the events it causes */
} MmvDemux;

typedef struct {
  GstElementClass parent_class;
} MmvDemuxClass;

G_DEFINE_TYPE(MmvDemux, mmv_demux, GST_TYPE_ELEMENT)

static GstStaticPadTemplate demux_sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-mmv"));
static GstStaticPadTemplate demux_src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-mmv"));

static GstClockTime frame_pts(const MmvDemux* d, guint64 i) {
  return gst_util_uint64_scale(i, GST_SECOND * (guint64)d->info.frame_rate_den, d->info.frame_rate_num);
}

/* The frame shown at time t: the last one whose PTS is <= t. */
static guint32 frame_at(const MmvDemux* d, guint64 t) {
  guint64 i = gst_util_uint64_scale(t, d->info.frame_rate_num, GST_SECOND * (guint64)d->info.frame_rate_den);
  while (i > 0 && frame_pts(d, i) > t) i--;
  while (frame_pts(d, i + 1) <= t) i++;
  return i > d->info.frame_count ? d->info.frame_count : (guint32)i;
}

static void demux_reset(MmvDemux* d) {
  if (d->pending) g_byte_array_unref(d->pending);
  d->pending = g_byte_array_new();
  gst_clear_buffer(&d->stream);
  memset(&d->info, 0, sizeof d->info);
  d->next_frame = 0;
  gst_segment_init(&d->segment, GST_FORMAT_TIME);
  d->need_segment = TRUE;
  d->seqnum = gst_util_seqnum_next();
}

/* Validates the collected bytes (mmdec_open) and announces the stream. */
static gboolean demux_parse(MmvDemux* d) {
  gchar* id = gst_pad_create_stream_id(d->srcpad, GST_ELEMENT(d), NULL);
  gst_pad_push_event(d->srcpad, gst_event_new_stream_start(id));
  g_free(id);
  gsize size = d->pending->len;
  d->stream = gst_buffer_new_wrapped(g_byte_array_free(d->pending, FALSE), size);
  d->pending = g_byte_array_new();
  GstMapInfo map;
  gst_buffer_map(d->stream, &map, GST_MAP_READ);
  MmdecSettings s;
  mmdec_default_settings(&s);
  MmdecContext* c = NULL;
  int r = mmdec_open(&c, map.data, map.size, &s);
  if (r == 0) r = mmdec_get_info(c, &d->info);
  gst_buffer_unmap(d->stream, &map);
  if (r < 0 || d->info.frame_rate_num == 0 || d->info.frame_rate_den == 0) {
    GST_ELEMENT_ERROR(d, STREAM, DEMUX, ("Not a valid morph-map stream"),
                      ("%s", c ? mmdec_last_error(c) : mmdec_error_string(r)));
    mmdec_close(&c);
    return FALSE;
  }
  mmdec_close(&c);
  GST_INFO_OBJECT(d, "%ux%u, %u frames at %u/%u fps, alpha %u", d->info.width, d->info.height, d->info.frame_count,
                  d->info.frame_rate_num, d->info.frame_rate_den, d->info.has_alpha);
  GstCaps* caps = gst_caps_new_simple("video/x-mmv", "width", G_TYPE_INT, (gint)d->info.width, "height",
                                      G_TYPE_INT, (gint)d->info.height, "framerate", GST_TYPE_FRACTION,
                                      (gint)d->info.frame_rate_num, (gint)d->info.frame_rate_den,
                                      "codec_data", GST_TYPE_BUFFER, d->stream, NULL);
  gst_pad_push_event(d->srcpad, gst_event_new_caps(caps));
  gst_caps_unref(caps);
  d->segment.duration = frame_pts(d, d->info.frame_count);
  return TRUE;
}

/* Pushes the segment if one is due, then the next frame. */
static GstFlowReturn demux_push_next(MmvDemux* d) {
  if (d->need_segment) {
    d->next_frame = frame_at(d, d->segment.start);
    GstEvent* e = gst_event_new_segment(&d->segment);
    gst_event_set_seqnum(e, d->seqnum);
    gst_pad_push_event(d->srcpad, e);
    d->need_segment = FALSE;
  }
  guint32 i = d->next_frame;
  GstClockTime pts = frame_pts(d, i);
  if (i >= d->info.frame_count || (GST_CLOCK_TIME_IS_VALID(d->segment.stop) && pts >= d->segment.stop))
    return GST_FLOW_EOS;
  GstBuffer* b = gst_buffer_new_allocate(NULL, 4, NULL);
  guint8 le[4];
  GST_WRITE_UINT32_LE(le, i);
  gst_buffer_fill(b, 0, le, 4);
  GST_BUFFER_PTS(b) = GST_BUFFER_DTS(b) = pts;
  GST_BUFFER_DURATION(b) = frame_pts(d, (guint64)i + 1) - pts;
  GST_BUFFER_OFFSET(b) = i;
  d->segment.position = pts;
  d->next_frame = i + 1;
  return gst_pad_push(d->srcpad, b);
}

static void demux_push_eos(MmvDemux* d) {
  GstEvent* e = gst_event_new_eos();
  gst_event_set_seqnum(e, d->seqnum);
  gst_pad_push_event(d->srcpad, e);
}

/* Pull mode: the streaming thread. Reads the file, then one frame a turn. */
static void demux_loop(GstPad* pad) {
  MmvDemux* d = (MmvDemux*)GST_PAD_PARENT(pad);
  GstFlowReturn ret = GST_FLOW_OK;
  while (!d->stream) {
    GstBuffer* b = NULL;
    ret = gst_pad_pull_range(pad, d->pending->len, 1 << 16, &b);
    if (ret == GST_FLOW_EOS || (ret == GST_FLOW_OK && gst_buffer_get_size(b) == 0)) {
      gst_clear_buffer(&b);
      ret = GST_FLOW_OK;
      if (demux_parse(d)) break;
      gst_pad_pause_task(pad); /* demux_parse posted the error */
      demux_push_eos(d);
      return;
    }
    if (ret != GST_FLOW_OK) break;
    GstMapInfo map;
    gst_buffer_map(b, &map, GST_MAP_READ);
    g_byte_array_append(d->pending, map.data, (guint)map.size);
    gst_buffer_unmap(b, &map);
    gst_buffer_unref(b);
  }
  if (ret == GST_FLOW_OK) ret = demux_push_next(d);
  if (ret == GST_FLOW_OK) return;
  GST_DEBUG_OBJECT(d, "pausing: %s", gst_flow_get_name(ret));
  gst_pad_pause_task(pad);
  if (ret == GST_FLOW_EOS) {
    demux_push_eos(d);
  } else if (ret == GST_FLOW_NOT_LINKED || ret < GST_FLOW_EOS) {
    GST_ELEMENT_FLOW_ERROR(d, ret);
    demux_push_eos(d);
  }
}

static gboolean demux_sink_activate(GstPad* pad, GstObject* parent) {
  (void)parent;
  GstQuery* q = gst_query_new_scheduling();
  gboolean pull = gst_pad_peer_query(pad, q) &&
                  gst_query_has_scheduling_mode_with_flags(q, GST_PAD_MODE_PULL, GST_SCHEDULING_FLAG_SEEKABLE);
  gst_query_unref(q);
  return gst_pad_activate_mode(pad, pull ? GST_PAD_MODE_PULL : GST_PAD_MODE_PUSH, TRUE);
}

static gboolean demux_sink_activate_mode(GstPad* pad, GstObject* parent, GstPadMode mode, gboolean active) {
  MmvDemux* d = (MmvDemux*)parent;
  if (mode == GST_PAD_MODE_PUSH) return TRUE;
  if (mode != GST_PAD_MODE_PULL) return FALSE;
  d->pull_mode = active;
  return active ? gst_pad_start_task(pad, (GstTaskFunction)demux_loop, pad, NULL) : gst_pad_stop_task(pad);
}

/* Push mode: collect the file. */
static GstFlowReturn demux_chain(GstPad* pad, GstObject* parent, GstBuffer* b) {
  (void)pad;
  MmvDemux* d = (MmvDemux*)parent;
  GstMapInfo map;
  gst_buffer_map(b, &map, GST_MAP_READ);
  g_byte_array_append(d->pending, map.data, (guint)map.size);
  gst_buffer_unmap(b, &map);
  gst_buffer_unref(b);
  return GST_FLOW_OK;
}

static gboolean demux_sink_event(GstPad* pad, GstObject* parent, GstEvent* e) {
  MmvDemux* d = (MmvDemux*)parent;
  switch (GST_EVENT_TYPE(e)) {
    case GST_EVENT_EOS: { /* push mode: the whole file has arrived */
      gst_event_unref(e);
      if (d->stream) return TRUE;
      if (!demux_parse(d)) {
        demux_push_eos(d);
        return FALSE;
      }
      GstFlowReturn ret;
      while ((ret = demux_push_next(d)) == GST_FLOW_OK) {
      }
      if (ret == GST_FLOW_NOT_LINKED || ret < GST_FLOW_EOS) GST_ELEMENT_FLOW_ERROR(d, ret);
      if (ret != GST_FLOW_FLUSHING) demux_push_eos(d);
      return TRUE;
    }
    case GST_EVENT_CAPS:
    case GST_EVENT_SEGMENT:
    case GST_EVENT_STREAM_START: /* ours replace upstream's byte-level ones */
      gst_event_unref(e);
      return TRUE;
    case GST_EVENT_FLUSH_STOP:
      g_byte_array_set_size(d->pending, 0);
      return gst_pad_event_default(pad, parent, e);
    default:
      return gst_pad_event_default(pad, parent, e);
  }
}

/* A flushing TIME seek in pull mode: flush downstream, stop the streaming
 * thread, set the segment, restart at the frame shown at its start. */
static gboolean demux_seek(MmvDemux* d, GstEvent* e) {
  gdouble rate;
  GstFormat format;
  GstSeekFlags flags;
  GstSeekType start_type, stop_type;
  gint64 start, stop;
  gst_event_parse_seek(e, &rate, &format, &flags, &start_type, &start, &stop_type, &stop);
  if (!d->pull_mode || format != GST_FORMAT_TIME || rate <= 0.0 || !(flags & GST_SEEK_FLAG_FLUSH)) {
    GST_DEBUG_OBJECT(d, "refusing seek: needs pull mode, TIME, a positive rate and FLUSH");
    return FALSE;
  }
  guint32 seqnum = gst_event_get_seqnum(e);
  GstEvent* fe = gst_event_new_flush_start();
  gst_event_set_seqnum(fe, seqnum);
  gst_pad_push_event(d->srcpad, fe);
  gst_pad_pause_task(d->sinkpad);
  GST_PAD_STREAM_LOCK(d->sinkpad);
  gst_segment_do_seek(&d->segment, rate, format, flags, start_type, (guint64)start, stop_type, (guint64)stop,
                      NULL);
  /* Every frame is a keyframe: snapping moves the start to the frame's PTS. */
  if (d->stream && (flags & (GST_SEEK_FLAG_KEY_UNIT | GST_SEEK_FLAG_SNAP_BEFORE)) &&
      !(flags & GST_SEEK_FLAG_ACCURATE)) {
    d->segment.start = d->segment.time = d->segment.position = frame_pts(d, frame_at(d, d->segment.start));
  }
  d->need_segment = TRUE;
  d->seqnum = seqnum;
  fe = gst_event_new_flush_stop(TRUE);
  gst_event_set_seqnum(fe, seqnum);
  gst_pad_push_event(d->srcpad, fe);
  gst_pad_start_task(d->sinkpad, (GstTaskFunction)demux_loop, d->sinkpad, NULL);
  GST_PAD_STREAM_UNLOCK(d->sinkpad);
  return TRUE;
}

static gboolean demux_src_event(GstPad* pad, GstObject* parent, GstEvent* e) {
  MmvDemux* d = (MmvDemux*)parent;
  if (GST_EVENT_TYPE(e) == GST_EVENT_SEEK) {
    gboolean ok = demux_seek(d, e);
    gst_event_unref(e);
    return ok;
  }
  return gst_pad_event_default(pad, parent, e);
}

static gboolean demux_src_query(GstPad* pad, GstObject* parent, GstQuery* q) {
  MmvDemux* d = (MmvDemux*)parent;
  GstFormat format;
  switch (GST_QUERY_TYPE(q)) {
    case GST_QUERY_DURATION:
      gst_query_parse_duration(q, &format, NULL);
      if (format != GST_FORMAT_TIME || !d->stream) return FALSE;
      gst_query_set_duration(q, GST_FORMAT_TIME, (gint64)frame_pts(d, d->info.frame_count));
      return TRUE;
    case GST_QUERY_SEEKING:
      gst_query_parse_seeking(q, &format, NULL, NULL, NULL);
      if (format != GST_FORMAT_TIME) return FALSE;
      gst_query_set_seeking(q, GST_FORMAT_TIME, d->pull_mode, 0,
                            d->stream ? (gint64)frame_pts(d, d->info.frame_count) : -1);
      return TRUE;
    default:
      return gst_pad_query_default(pad, parent, q);
  }
}

static GstStateChangeReturn demux_change_state(GstElement* element, GstStateChange transition) {
  MmvDemux* d = (MmvDemux*)element;
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED) demux_reset(d);
  GstStateChangeReturn ret = GST_ELEMENT_CLASS(mmv_demux_parent_class)->change_state(element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) demux_reset(d);
  return ret;
}

static void mmv_demux_finalize(GObject* object) {
  MmvDemux* d = (MmvDemux*)object;
  g_byte_array_unref(d->pending);
  gst_clear_buffer(&d->stream);
  G_OBJECT_CLASS(mmv_demux_parent_class)->finalize(object);
}

static void mmv_demux_class_init(MmvDemuxClass* klass) {
  GstElementClass* ec = GST_ELEMENT_CLASS(klass);
  G_OBJECT_CLASS(klass)->finalize = mmv_demux_finalize;
  ec->change_state = demux_change_state;
  gst_element_class_add_static_pad_template(ec, &demux_sink_template);
  gst_element_class_add_static_pad_template(ec, &demux_src_template);
  gst_element_class_set_static_metadata(ec, "Morph-map video demuxer", "Codec/Demuxer",
                                        "Splits a .mmv stream into frames (frame indices)", "morph-map");
}

static void mmv_demux_init(MmvDemux* d) {
  d->sinkpad = gst_pad_new_from_static_template(&demux_sink_template, "sink");
  gst_pad_set_activate_function(d->sinkpad, demux_sink_activate);
  gst_pad_set_activatemode_function(d->sinkpad, demux_sink_activate_mode);
  gst_pad_set_chain_function(d->sinkpad, demux_chain);
  gst_pad_set_event_function(d->sinkpad, demux_sink_event);
  gst_element_add_pad(GST_ELEMENT(d), d->sinkpad);
  d->srcpad = gst_pad_new_from_static_template(&demux_src_template, "src");
  gst_pad_set_event_function(d->srcpad, demux_src_event);
  gst_pad_set_query_function(d->srcpad, demux_src_query);
  gst_pad_use_fixed_caps(d->srcpad);
  gst_element_add_pad(GST_ELEMENT(d), d->srcpad);
  demux_reset(d);
}

/* -------------------------------------------------------------------- mmvdec */

typedef struct {
  GstVideoDecoder parent;
  MmdecContext* ctx;
  MmdecStreamInfo info;
  GstVideoInfo out_info;
} MmvDec;

typedef struct {
  GstVideoDecoderClass parent_class;
} MmvDecClass;

G_DEFINE_TYPE(MmvDec, mmv_dec, GST_TYPE_VIDEO_DECODER)

static GstStaticPadTemplate dec_sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-mmv"));
static GstStaticPadTemplate dec_src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE("{ RGB, RGBA }")));

static gboolean dec_stop(GstVideoDecoder* vd) {
  mmdec_close(&((MmvDec*)vd)->ctx);
  return TRUE;
}

/* The caps carry the whole stream (codec_data): open it. */
static gboolean dec_set_format(GstVideoDecoder* vd, GstVideoCodecState* state) {
  MmvDec* d = (MmvDec*)vd;
  if (!state->codec_data) {
    GST_ELEMENT_ERROR(d, STREAM, DECODE, ("No stream in the caps"), ("video/x-mmv caps need codec_data"));
    return FALSE;
  }
  mmdec_close(&d->ctx);
  MmdecSettings s;
  mmdec_default_settings(&s);
  s.output_alpha = 1;
  GstMapInfo map;
  gst_buffer_map(state->codec_data, &map, GST_MAP_READ);
  int r = mmdec_open(&d->ctx, map.data, map.size, &s);
  gst_buffer_unmap(state->codec_data, &map);
  if (r == 0) r = mmdec_get_info(d->ctx, &d->info);
  if (r < 0) {
    GST_ELEMENT_ERROR(d, STREAM, DECODE, ("Not a valid morph-map stream"),
                      ("%s", d->ctx ? mmdec_last_error(d->ctx) : mmdec_error_string(r)));
    mmdec_close(&d->ctx);
    return FALSE;
  }
  GstVideoCodecState* out = gst_video_decoder_set_output_state(
      vd, d->info.has_alpha ? GST_VIDEO_FORMAT_RGBA : GST_VIDEO_FORMAT_RGB, d->info.width, d->info.height, state);
  gst_video_colorimetry_from_string(&out->info.colorimetry, GST_VIDEO_COLORIMETRY_SRGB);
  d->out_info = out->info;
  gst_video_codec_state_unref(out);
  return gst_video_decoder_negotiate(vd);
}

static GstFlowReturn dec_handle_frame(GstVideoDecoder* vd, GstVideoCodecFrame* frame) {
  MmvDec* d = (MmvDec*)vd;
  GstFlowReturn ret = GST_FLOW_OK;
  guint8 le[4];
  if (!d->ctx || gst_buffer_extract(frame->input_buffer, 0, le, 4) != 4) {
    GST_ELEMENT_ERROR(d, STREAM, DECODE, ("No stream, or a buffer that is not a frame index"), (NULL));
    gst_video_decoder_drop_frame(vd, frame);
    return GST_FLOW_ERROR;
  }
  MmdecPicture p;
  int r = mmdec_decode_frame(d->ctx, GST_READ_UINT32_LE(le), &p);
  if (r < 0) {
    GST_VIDEO_DECODER_ERROR(d, 1, STREAM, DECODE, ("Frame %u cannot be decoded", GST_READ_UINT32_LE(le)),
                            ("%s", mmdec_last_error(d->ctx)), ret);
    gst_video_decoder_drop_frame(vd, frame);
    return ret;
  }
  ret = gst_video_decoder_allocate_output_frame(vd, frame);
  GstVideoFrame vf;
  if (ret == GST_FLOW_OK && !gst_video_frame_map(&vf, &d->out_info, frame->output_buffer, GST_MAP_WRITE))
    ret = GST_FLOW_ERROR;
  if (ret != GST_FLOW_OK) {
    mmdec_picture_unref(&p);
    gst_video_decoder_drop_frame(vd, frame);
    return ret;
  }
  /* GStreamer's rows may be padded (RGB: to 4 bytes); copy row by row. */
  guint8* dst = GST_VIDEO_FRAME_PLANE_DATA(&vf, 0);
  gint dst_stride = GST_VIDEO_FRAME_PLANE_STRIDE(&vf, 0);
  gsize row = (gsize)p.width * (p.format == MMDEC_PIXEL_RGBA32 ? 4 : 3);
  for (guint32 y = 0; y < p.height; y++) memcpy(dst + (gsize)y * (gsize)dst_stride, p.data + (ptrdiff_t)y * p.stride, row);
  gst_video_frame_unmap(&vf);
  mmdec_picture_unref(&p);
  return gst_video_decoder_finish_frame(vd, frame);
}

static void mmv_dec_class_init(MmvDecClass* klass) {
  GstElementClass* ec = GST_ELEMENT_CLASS(klass);
  GstVideoDecoderClass* vc = GST_VIDEO_DECODER_CLASS(klass);
  vc->stop = dec_stop;
  vc->set_format = dec_set_format;
  vc->handle_frame = dec_handle_frame;
  gst_element_class_add_static_pad_template(ec, &dec_sink_template);
  gst_element_class_add_static_pad_template(ec, &dec_src_template);
  gst_element_class_set_static_metadata(ec, "Morph-map video decoder", "Codec/Decoder/Video",
                                        "Decodes morph-map video with libmmdec", "morph-map");
}

static void mmv_dec_init(MmvDec* d) {
  gst_video_decoder_set_packetized(GST_VIDEO_DECODER(d), TRUE);
  /* A frame that cannot be decoded is an error (max-errors=-1: skip it). */
  gst_video_decoder_set_max_errors(GST_VIDEO_DECODER(d), 0);
}

/* -------------------------------------------------------------------- plugin */

static void mmv_typefind(GstTypeFind* tf, gpointer user_data) {
  (void)user_data;
  const guint8* data = gst_type_find_peek(tf, 0, sizeof mmv_signature);
  if (data && memcmp(data, mmv_signature, sizeof mmv_signature) == 0)
    gst_type_find_suggest_empty_simple(tf, GST_TYPE_FIND_MAXIMUM, "video/x-mmv");
}

static gboolean plugin_init(GstPlugin* plugin) {
  GST_DEBUG_CATEGORY_INIT(mmv_debug, "mmv", 0, "morph-map video");
  return gst_type_find_register(plugin, "video/x-mmv", GST_RANK_PRIMARY, mmv_typefind, "mmv",
                                gst_caps_new_empty_simple("video/x-mmv"), NULL, NULL) &&
         gst_element_register(plugin, "mmvdemux", GST_RANK_PRIMARY, mmv_demux_get_type()) &&
         gst_element_register(plugin, "mmvdec", GST_RANK_PRIMARY, mmv_dec_get_type());
}

#define PACKAGE "morphmap"
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, mmv, "Morph-map video (.mmv): demuxer and decoder",
                  plugin_init, MMV_VERSION, GST_LICENSE_UNKNOWN, "morphmap", "morph-map video codec")
