//! The second thread of a one-shot check of a large scene. Both threads
//! read segments ([`raykit_parser::SegmentReader`]); this one builds the
//! scene of all of them, in file order. Which thread reads a segment is
//! settled as they go, by whichever claims it first ([`Claims`]): the
//! second thread claims the segment after the one this thread has
//! reached; this thread reads the segment it reaches, in order, when the
//! second thread has not claimed it, and while it waits for one the
//! second thread is still reading, it reads one of the next few ahead.
//! A fixed share would leave one thread waiting whenever the two cores
//! run at different speeds, which on a virtual machine they often do.
//! The pieces are dropped by the thread that read them: memory is
//! cheapest freed by the thread that took it.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, sync_channel, Receiver, Sender, TryRecvError};

use raykit_parser::{NothingAhead, Piece, ReadAhead, ReadSegment, Reading, SegmentReader};
use raykit_scene::SceneBuilder;
use raykit_span::{FileId, SourceDb};

/// How many segments past the one it waits for this thread may read
/// ahead: enough to keep it busy while the second thread ends one.
const READ_AHEAD_HERE: usize = 4;

/// A segment as it was read ahead.
struct Segment {
    index: usize,
    read: Option<ReadSegment>,
    pieces: Vec<Piece>,
    /// Read on the second thread, which takes its pieces back to drop.
    by_second_thread: bool,
}

/// Which thread reads which segment: the first to claim it.
struct Claims {
    /// Every segment's, the last (read in order only) included.
    taken: Vec<AtomicBool>,
    /// The segment the reader in order has reached.
    reached: AtomicUsize,
    /// The reader in order has read the whole file.
    done: AtomicBool,
}

impl Claims {
    /// Claims for the segments up to the last, which follows those that
    /// may be read ahead, `0..last`.
    fn new(last: usize) -> Self {
        Claims {
            taken: (0..=last).map(|_| AtomicBool::new(false)).collect(),
            reached: AtomicUsize::new(0),
            done: AtomicBool::new(false),
        }
    }

    fn may_be_read_ahead(&self, index: usize) -> bool {
        index + 1 < self.taken.len()
    }

    /// Whether this call is the first to claim segment `index`.
    fn claim(&self, index: usize) -> bool {
        self.taken
            .get(index)
            .is_some_and(|taken| !taken.swap(true, Ordering::AcqRel))
    }

    /// Claims the segment the second thread reads next, `from` or later:
    /// never one the reader in order has reached. `None` when there is
    /// none left, or the reading is over.
    fn next_for_second_thread(&self, from: usize) -> Option<usize> {
        let mut index = from;
        loop {
            if self.done.load(Ordering::Relaxed) {
                return None;
            }
            index = index.max(self.reached.load(Ordering::Relaxed) + 1);
            if !self.may_be_read_ahead(index) {
                return None;
            }
            if self.claim(index) {
                return Some(index);
            }
            index += 1;
        }
    }
}

/// Runs `read` with the segments of `root` read ahead, on a second thread
/// and this one, when the file has any and the machine a second core (and
/// a thread can be had); their pieces go to `builder`.
pub(crate) fn with_second_thread<R>(
    db: &SourceDb,
    root: FileId,
    reading: &Reading,
    builder: &RefCell<SceneBuilder>,
    read: impl FnOnce(&mut dyn ReadAhead) -> R,
) -> R {
    let mut segments_ahead = SegmentReader::new(db, root, *reading);
    // Asked only of a large scene: the answer takes a few system calls.
    let one_core = || std::thread::available_parallelism().map_or(1, |n| n.get()) < 2;
    if segments_ahead.segments().is_empty() || one_core() {
        return read(&mut NothingAhead);
    }
    let claims = Claims::new(segments_ahead.segments().end);
    // One segment waits while this thread takes another: the second thread
    // is never more than two segments ahead, nor their pieces held longer.
    let (finished, segments) = sync_channel::<Segment>(1);
    let (spare, emptied) = channel::<Vec<Piece>>();
    std::thread::scope(|scope| {
        let claims = &claims;
        let second_thread = std::thread::Builder::new().spawn_scoped(scope, move || {
            let mut from = 0;
            while let Some(index) = claims.next_for_second_thread(from) {
                from = index + 1;
                let reused = emptied.try_recv().ok();
                let mut pieces = room_for_pieces(reused, segments_ahead.reading());
                let read = segments_ahead.read(index, &mut |piece| pieces.push(piece));
                let segment = Segment {
                    index,
                    read,
                    pieces,
                    by_second_thread: true,
                };
                if finished.send(segment).is_err() {
                    break;
                }
            }
            drop(finished);
            // What this thread allocated, it frees.
            for pieces in emptied {
                drop(pieces);
            }
        });
        if second_thread.is_err() {
            // No thread to be had: every segment is read in order.
            return read(&mut NothingAhead);
        }
        let here = SegmentReader::new(db, root, *reading);
        let mut ahead = TwoThreads::new(claims, segments, spare, builder, here);
        let result = read(&mut ahead);
        claims.done.store(true, Ordering::Relaxed);
        ahead.give_back_all();
        result
    })
}

/// An emptied vector, or a new one, with room for a segment's pieces: one
/// per 16 bytes (a sphere takes 32). Room not written is not resident,
/// while a vector that grows by doubling copies its pieces into fresh
/// pages each time.
fn room_for_pieces(reused: Option<Vec<Piece>>, reading: &Reading) -> Vec<Piece> {
    let mut pieces = reused.unwrap_or_default();
    pieces.clear();
    pieces.reserve(reading.segment_bytes() / 16);
    pieces
}

/// The reader in order's side: takes the segments read ahead, in order.
struct TwoThreads<'a> {
    claims: &'a Claims,
    segments: Receiver<Segment>,
    spare: Sender<Vec<Piece>>,
    builder: &'a RefCell<SceneBuilder>,
    /// Reads segments ahead on this thread.
    here: SegmentReader<'a>,
    /// The emptied pieces of segments read ahead here.
    rooms: Vec<Vec<Piece>>,
    /// Segments read ahead (on either thread) and not yet asked for.
    early: Vec<Segment>,
    /// The segment offered last.
    offered: Option<Segment>,
}

impl<'a> TwoThreads<'a> {
    fn new(
        claims: &'a Claims,
        segments: Receiver<Segment>,
        spare: Sender<Vec<Piece>>,
        builder: &'a RefCell<SceneBuilder>,
        here: SegmentReader<'a>,
    ) -> Self {
        TwoThreads {
            claims,
            segments,
            spare,
            builder,
            here,
            rooms: Vec::new(),
            early: Vec::new(),
            offered: None,
        }
    }

    fn give_back(&mut self, mut segment: Segment) {
        if segment.by_second_thread {
            // Once the second thread has ended, they are dropped here.
            let _ = self.spare.send(segment.pieces);
        } else {
            segment.pieces.clear();
            self.rooms.push(segment.pieces);
        }
    }

    /// Gives every segment held or waiting back to be dropped, and lets the
    /// second thread end.
    fn give_back_all(mut self) {
        let held = self.offered.take().into_iter();
        for segment in held.chain(std::mem::take(&mut self.early)) {
            self.give_back(segment);
        }
        while let Ok(segment) = self.segments.try_recv() {
            self.give_back(segment);
        }
    }

    /// Segment `index`, which the second thread or this one has claimed,
    /// once it has been read; `None` if the second thread ended first.
    fn wait_for(&mut self, index: usize) -> Option<Segment> {
        loop {
            if let Some(at) = self.early.iter().position(|s| s.index == index) {
                return Some(self.early.swap_remove(at));
            }
            let received = match self.segments.try_recv() {
                Ok(segment) => segment,
                Err(TryRecvError::Empty) if self.read_one_ahead(index) => continue,
                Err(TryRecvError::Empty) => self.segments.recv().ok()?,
                Err(TryRecvError::Disconnected) => return None,
            };
            if received.index < index {
                self.give_back(received);
            } else {
                self.early.push(received);
            }
        }
    }

    /// Reads here the first of the few segments after `wanted` that no
    /// thread has claimed; false if there is none.
    fn read_one_ahead(&mut self, wanted: usize) -> bool {
        let claims = self.claims;
        let Some(index) = (wanted + 1..=wanted + READ_AHEAD_HERE)
            .take_while(|&i| claims.may_be_read_ahead(i))
            .find(|&i| claims.claim(i))
        else {
            return false;
        };
        let mut pieces = room_for_pieces(self.rooms.pop(), self.here.reading());
        let read = self.here.read(index, &mut |piece| pieces.push(piece));
        self.early.push(Segment {
            index,
            read,
            pieces,
            by_second_thread: false,
        });
        true
    }
}

impl ReadAhead for TwoThreads<'_> {
    fn ready(&mut self, index: usize) -> Option<ReadSegment> {
        if let Some(segment) = self.offered.take() {
            self.give_back(segment);
        }
        self.claims.reached.store(index, Ordering::Relaxed);
        // Segments read ahead and passed over are not wanted any more.
        while let Some(at) = self.early.iter().position(|s| s.index < index) {
            let passed = self.early.swap_remove(at);
            self.give_back(passed);
        }
        if !self.claims.may_be_read_ahead(index) || self.claims.claim(index) {
            // Nobody has read it: it is read in order.
            return None;
        }
        let segment = self.wait_for(index)?;
        let read = segment.read;
        self.offered = Some(segment);
        read
    }

    fn hand_over(&mut self) {
        let mut builder = self.builder.borrow_mut();
        for piece in self.offered.iter().flat_map(|segment| &segment.pieces) {
            builder.push(piece);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

    use raykit_diagnostics::Diagnostic;
    use raykit_preprocessor::{NoFiles, Options, TokenSource};
    use raykit_scene::{BuildOptions, Scene};
    use raykit_span::SourceFile;

    use super::*;
    use crate::{analyze, AnalysisOptions};

    /// Segments of a few lines each.
    const TINY: Reading = Reading {
        batch: 64,
        split_files_from: 0,
        split_unit: 200,
    };

    fn grid_of_spheres() -> (SourceDb, FileId) {
        let mut text = String::from("surface red diffuse 1 0 0\ngrid 8 8 8\n");
        for i in 0..600 {
            text += &format!("  sphere red 0.4 {i} {} 0 translate 0 0 (1 + {i})\n", i % 7);
        }
        let mut db = SourceDb::new();
        let root = db.add(SourceFile::from_text("grid.ray", None, text + "end\n"));
        (db, root)
    }

    /// Counts the segments handed over.
    struct Counting<'a> {
        ahead: &'a mut dyn ReadAhead,
        taken: usize,
    }

    impl ReadAhead for Counting<'_> {
        fn ready(&mut self, index: usize) -> Option<ReadSegment> {
            self.ahead.ready(index)
        }

        fn hand_over(&mut self) {
            self.taken += 1;
            self.ahead.hand_over();
        }
    }

    /// Reads the root of `db` in order into `builder`, taking the segments
    /// `ahead` offers: the errors, and how many segments were taken.
    fn read_in_order(
        db: &SourceDb,
        root: FileId,
        builder: &RefCell<SceneBuilder>,
        ahead: &mut dyn ReadAhead,
    ) -> (Vec<Diagnostic>, usize) {
        let mut db = db.clone();
        let options = Options::default();
        let mut source = TokenSource::new(&mut db, root, &options, &NoFiles);
        let mut counting = Counting { ahead, taken: 0 };
        let diagnostics = raykit_parser::parse_pieces_in_batches(
            &mut source,
            root,
            &TINY,
            &mut counting,
            &mut |piece| builder.borrow_mut().push(&piece),
        );
        (diagnostics, counting.taken)
    }

    fn new_builder() -> RefCell<SceneBuilder> {
        RefCell::new(SceneBuilder::new(&BuildOptions::default()))
    }

    fn scene_read_on_one_thread(db: &SourceDb, root: FileId) -> Scene {
        let builder = new_builder();
        let (diagnostics, _) = read_in_order(db, root, &builder, &mut NothingAhead);
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        builder.into_inner().finish().scene
    }

    #[test]
    fn the_two_threads_share_the_segments() {
        let (db, root) = grid_of_spheres();
        let builder = new_builder();
        let (diagnostics, taken) = with_second_thread(&db, root, &TINY, &builder, |ahead| {
            read_in_order(&db, root, &builder, ahead)
        });
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        let segments = SegmentReader::new(&db, root, TINY).segments().len();
        assert!(segments > 20, "{segments} segments");
        // How many are read ahead depends on how fast each thread runs.
        assert!(taken <= segments, "{taken} of {segments} taken");
        let scene = builder.into_inner().finish().scene;
        assert_eq!(
            scene.nodes.len(),
            602,
            "the world, the grid and its spheres"
        );
        assert!(scene == scene_read_on_one_thread(&db, root));
    }

    #[test]
    fn while_the_second_thread_reads_a_segment_this_one_reads_the_next_few() {
        let (db, root) = grid_of_spheres();
        let claims = Claims::new(SegmentReader::new(&db, root, TINY).segments().end);
        // A slow second thread: it has claimed segment 1, and it ends it
        // once this thread has claimed every segment it may read meanwhile.
        assert!(claims.claim(1));
        let (finished, segments) = sync_channel(1);
        let (spare, _emptied) = channel();
        let builder = new_builder();
        let (diagnostics, taken) = std::thread::scope(|scope| {
            let claims = &claims;
            let db = &db;
            scope.spawn(move || {
                let started = Instant::now();
                let claimed = |index: usize| claims.taken[index].load(Ordering::Acquire);
                while !(2..=1 + READ_AHEAD_HERE).all(claimed)
                    && started.elapsed() < Duration::from_secs(60)
                {
                    std::thread::yield_now();
                }
                let mut pieces = Vec::new();
                let read = SegmentReader::new(db, root, TINY).read(1, &mut |p| pieces.push(p));
                let segment = Segment {
                    index: 1,
                    read,
                    pieces,
                    by_second_thread: true,
                };
                finished.send(segment).unwrap();
            });
            let here = SegmentReader::new(db, root, TINY);
            let mut ahead = TwoThreads::new(claims, segments, spare, &builder, here);
            let read = read_in_order(db, root, &builder, &mut ahead);
            ahead.give_back_all();
            read
        });
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        // Segment 1 from the second thread, the few after it read here
        // ahead; the rest in order.
        assert_eq!(taken, 1 + READ_AHEAD_HERE);
        assert!(builder.into_inner().finish().scene == scene_read_on_one_thread(&db, root));
    }

    #[test]
    fn the_second_thread_claims_only_segments_not_reached_nor_claimed() {
        let claims = Claims::new(10);
        assert_eq!(claims.next_for_second_thread(0), Some(1));
        claims.reached.store(4, Ordering::Relaxed);
        assert!(claims.claim(5), "this thread reads segment 5 ahead");
        assert_eq!(claims.next_for_second_thread(2), Some(6));
        assert_eq!(claims.next_for_second_thread(7), Some(7));
        claims.reached.store(8, Ordering::Relaxed);
        assert_eq!(claims.next_for_second_thread(8), Some(9));
        // Segment 10 is the last: read in order only.
        assert_eq!(claims.next_for_second_thread(10), None);
        assert!(!claims.may_be_read_ahead(10));
        claims.reached.store(2, Ordering::Relaxed);
        claims.done.store(true, Ordering::Relaxed);
        assert_eq!(claims.next_for_second_thread(3), None);
    }

    #[test]
    fn a_scene_read_on_two_threads_is_the_scene_read_on_one() {
        let (db, root) = grid_of_spheres();
        let text = db.get(root).text.to_string();
        let analysis = |keep_syntax, reading| {
            let options = AnalysisOptions {
                keep_syntax,
                reading,
                ..AnalysisOptions::default()
            };
            analyze(
                "grid.ray",
                None,
                text.clone().into_bytes(),
                &options,
                &NoFiles,
            )
        };
        let one = analysis(true, TINY);
        let two = analysis(false, TINY);
        assert_eq!(two.diagnostics(), one.diagnostics());
        assert!(two.scene.scene == one.scene.scene);
        assert!(one.diagnostics().is_empty());
    }
}
