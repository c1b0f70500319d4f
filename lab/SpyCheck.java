// lcm-spy's own window and decoder (lcm.spy.Spy from Debian's lcm.jar) on a bus for a while, then
// the channels it lists with the type each was decoded as: the headless check behind
// `scripts/rig spy --check`. In package lcm.spy to read the Spy's channel list, which is
// package-private.
//   java -cp lcm.jar:...:ffrig_lcmtypes.jar:ffrig_spycheck.jar lcm.spy.SpyCheck URL SECONDS
//        [PREFIX [SCREENSHOT.png]]
// Saves a picture of the spy window (its Swing contents drawn off screen) if asked, prints "CHANNEL TYPE received N errors E" per channel (TYPE "?" when not decoded) and exits 0
// if at least one channel starting with PREFIX was seen and every such channel was decoded
// without errors, 1 otherwise.
package lcm.spy;

import java.awt.Frame;
import java.awt.Graphics2D;
import java.awt.image.BufferedImage;
import java.io.File;
import java.util.ArrayList;
import java.util.List;

public class SpyCheck {
  public static void main(String[] args) throws Exception {
    if (args.length < 2) {
      System.err.println("usage: SpyCheck URL SECONDS [PREFIX [SCREENSHOT.png]]");
      System.exit(2);
    }
    String url = args[0];
    long millis = (long) (Double.parseDouble(args[1]) * 1000);
    String prefix = args.length > 2 ? args[2] : "FFRIG_";
    String screenshot = args.length > 3 ? args[3] : null;
    Spy spy = new Spy(url);
    Thread.sleep(millis);
    if (screenshot != null) saveWindow(screenshot);
    List<ChannelData> channels = null;
    for (int attempt = 0; channels == null; ++attempt) {
      try {
        channels = new ArrayList<ChannelData>(spy.channelList);
      } catch (java.util.ConcurrentModificationException e) {
        if (attempt > 100) throw e;
      }
    }
    int seen = 0, bad = 0;
    for (ChannelData cd : channels) {
      String type = cd.cls == null ? "?" : cd.cls.getName();
      System.out.println(cd.name + " " + type + " received " + cd.nreceived + " errors " + cd.nerrors);
      if (cd.name.startsWith(prefix)) {
        ++seen;
        if (cd.cls == null || cd.nerrors > 0) ++bad;
      }
    }
    System.out.println("spycheck: " + seen + " channels " + prefix + "*, " + (seen - bad)
        + " decoded, " + bad + " not");
    System.out.flush();
    System.exit(seen > 0 && bad == 0 ? 0 : 1);
  }

  /** Draws lcm-spy's window ("LCM Spy") into a PNG, on the Swing thread. */
  static void saveWindow(String path) throws Exception {
    final BufferedImage[] image = new BufferedImage[1];
    javax.swing.SwingUtilities.invokeAndWait(new Runnable() {
      public void run() {
        for (Frame f : Frame.getFrames()) {
          if (!f.isVisible() || !(f instanceof javax.swing.JFrame)) continue;
          java.awt.Container content = ((javax.swing.JFrame) f).getContentPane();
          image[0] = new BufferedImage(content.getWidth(), content.getHeight(),
              BufferedImage.TYPE_INT_RGB);
          Graphics2D g = image[0].createGraphics();
          content.printAll(g);
          g.dispose();
          return;
        }
      }
    });
    if (image[0] == null) throw new IllegalStateException("no lcm-spy window to draw");
    javax.imageio.ImageIO.write(image[0], "png", new java.io.File(path));
    System.out.println("spycheck: window picture " + path);
  }
}
